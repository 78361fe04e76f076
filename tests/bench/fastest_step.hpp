#pragma once
// The physical limit of a step on this rig, for motion_bench to print beside what the loop does.
#include <algorithm>
#include <cmath>
#include <optional>

#include "ballplate/common/rolling_ball.hpp"

namespace ballplate::bench {

/// The fastest rest-to-rest step the ball's physics allows: how long to rest at the target, and
/// when the ball first comes within 5 mm of it.
struct FastestStep {
    double restS = 0.0;
    double within5mmS = 0.0;
};

namespace detail {

// A ball at rest `fromM` out from the plate's centre, moved to the centre by a level plate that
// turns at `firstTurnShare` of the top rate to −u1, holds for h1, turns at the top rate through
// level to +u2, holds for h2 and turns back to level. The plate turning at ω about its centre
// flings the ball outward by 3/5·ω²·p (when `fling`). What the run ends in.
struct StepRun {
    double positionM, velocityMps, timeS, within5mmS;
};

inline StepRun runStep(double fromM, double u1, double h1, double u2, double h2,
                       double firstTurnShare, double tiltRateRadPerS, bool fling) {
    constexpr double kStepS = 0.0005;
    double p = fromM, v = 0.0, u = 0.0, t = 0.0;
    std::optional<double> within;
    auto advance = [&](double omega) {
        const double a = kRollingAccelerationMps2 * std::sin(u) +
                         (fling ? kHollowBallRollingFraction * omega * omega * p : 0.0);
        v += a * kStepS;
        p += v * kStepS;
        t += kStepS;
        if (!within && p < 0.005)
            within = t;
    };
    auto turnTo = [&](double target, double rate) {
        while (std::abs(target - u) > 1e-12) {
            const double step = std::clamp(target - u, -rate * kStepS, rate * kStepS);
            u += step;
            advance(step / kStepS);
        }
    };
    auto hold = [&](double s) {
        for (int i = 0; i < static_cast<int>(std::round(s / kStepS)); ++i)
            advance(0.0);
    };
    turnTo(-u1, firstTurnShare * tiltRateRadPerS);
    hold(h1);
    turnTo(u2, tiltRateRadPerS);
    hold(h2);
    turnTo(0.0, tiltRateRadPerS);
    return {p, v, t, within.value_or(t)};
}

}  // namespace detail

/// The fastest step from `fromM` out to the centre with the tilt within `tiltLimitRad` turning
/// at most at `tiltRateRadPerS` (the servos' speed: near level a servo degree tilts this plate
/// about a degree): the fastest of the bang-bang tilt profiles searched (the first turn slowed
/// to a share of the rate, each tilt 60-100 % of the limit); with `fling`, the plate's turn
/// flinging the ball outward as well. No delay and no tilt left for feedback: a floor for what
/// a loop can do, not a plan for it.
inline FastestStep fastestStep(double fromM, double tiltLimitRad, double tiltRateRadPerS,
                               bool fling) {
    std::optional<FastestStep> best;
    for (double share = 0.2; share <= 1.0001; share += 0.1)
        for (int i1 = 0; i1 <= 4; ++i1)
            for (int i2 = 0; i2 <= 4; ++i2) {
                const double u1 = tiltLimitRad * (0.6 + 0.1 * i1);
                const double u2 = tiltLimitRad * (0.6 + 0.1 * i2);
                // The second hold stops the ball; the first is what brings it to the centre.
                auto stopped = [&](double h1) {
                    double lo = 0.0, hi = 1.0;
                    for (int k = 0; k < 25; ++k) {
                        const double h2 = 0.5 * (lo + hi);
                        const auto r =
                            detail::runStep(fromM, u1, h1, u2, h2, share, tiltRateRadPerS, fling);
                        (r.velocityMps < 0.0 ? lo : hi) = h2;
                    }
                    return detail::runStep(fromM, u1, h1, u2, hi, share, tiltRateRadPerS, fling);
                };
                double lo = 0.0, hi = 1.0;
                for (int k = 0; k < 25; ++k) {
                    const double h1 = 0.5 * (lo + hi);
                    (stopped(h1).positionM > 0.0 ? lo : hi) = h1;
                }
                const detail::StepRun r = stopped(hi);
                if (std::abs(r.positionM) > 0.001 || std::abs(r.velocityMps) > 0.01)
                    continue;  // no rest at the centre with these tilts
                if (!best || r.timeS < best->restS)
                    best = FastestStep{r.timeS, r.within5mmS};
            }
    return best.value_or(FastestStep{});
}

}  // namespace ballplate::bench
