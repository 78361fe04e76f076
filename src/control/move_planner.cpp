#include "ballplate/control/move_planner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ballplate/common/rolling_ball.hpp"

namespace ballplate::control {
namespace {

struct Motion {
    double p = 0.0, v = 0.0, a = 0.0;
};

// Constant jerk `j` for `t` seconds, exactly.
Motion advance(const Motion& m, double j, double t) {
    return {m.p + m.v * t + m.a * t * t / 2.0 + j * t * t * t / 6.0,
            m.v + m.a * t + j * t * t / 2.0, m.a + j * t};
}

// The five constant-jerk pieces of the symmetric profile: up to +A, hold, through to −A, hold,
// back to 0.
std::vector<std::pair<double, double>> pieces(double accel, double jerk, double holdS) {
    const double rampS = accel / jerk;
    return {{rampS, jerk}, {holdS, 0.0}, {2.0 * rampS, -jerk}, {holdS, 0.0}, {rampS, jerk}};
}

double distance(double accel, double jerk, double holdS) {
    Motion m;
    for (const auto& [t, j] : pieces(accel, jerk, holdS))
        m = advance(m, j, t);
    return m.p;
}

}  // namespace

std::string MoveLimits::validate() const {
    if (!std::isfinite(maxAccelerationMps2) || maxAccelerationMps2 <= 0.0 ||
        maxAccelerationMps2 >= kRollingAccelerationMps2)
        return "move acceleration must be in (0, 3/5 g)";
    if (!std::isfinite(maxJerkMps3) || maxJerkMps3 <= 0.0)
        return "move jerk must be > 0";
    if (!std::isfinite(feedforwardLeadS) || feedforwardLeadS < 0.0 || feedforwardLeadS > 0.5)
        return "feedforward lead must be 0..0.5 s";
    return {};
}

double MoveLimits::stoppingDistanceM(double speedMps) const {
    const double v = std::abs(speedMps), a = maxAccelerationMps2, j = maxJerkMps3;
    // Below a²/j the acceleration never reaches its limit: a ramp up and down of √(v/j) each,
    // over which the speed falls symmetrically, so the mean speed is half.
    if (v <= a * a / j)
        return v * std::sqrt(v / j);
    return v * v / (2.0 * a) + v * a / (2.0 * j);
}

MoveLimits MoveLimits::forTilt(double feedforwardTiltRad, double tiltRateRadPerS) {
    MoveLimits limits;
    limits.maxAccelerationMps2 = kRollingAccelerationMps2 * std::sin(feedforwardTiltRad);
    limits.maxJerkMps3 = kRollingAccelerationMps2 * std::cos(feedforwardTiltRad) * tiltRateRadPerS;
    return limits;
}

MoveLimits MoveLimits::forRig(double tiltLimitRad, double servoSpeedDegPerS,
                              double servoResponseS) {
    MoveLimits limits = forTilt(kMoveTiltShare * tiltLimitRad,
                                0.5 * kMoveTiltShare * servoSpeedDegPerS * kPi / 180.0);
    limits.feedforwardLeadS = servoResponseS;
    return limits;
}

MoveLimits MoveLimits::forLoopDelay(double loopDelayS, double tiltPerLoopDelayRad) const {
    MoveLimits limits = *this;
    if (!(loopDelayS > 0.0) || !std::isfinite(loopDelayS))
        return limits;
    if (!(tiltPerLoopDelayRad > 0.0) || !std::isfinite(tiltPerLoopDelayRad))
        tiltPerLoopDelayRad = kMoveTiltPerLoopDelayRad;
    const double tiltRateRadPerS = tiltPerLoopDelayRad / loopDelayS;
    const double feedforwardTiltRad = std::asin(maxAccelerationMps2 / kRollingAccelerationMps2);
    limits.maxJerkMps3 = std::min(
        maxJerkMps3, kRollingAccelerationMps2 * std::cos(feedforwardTiltRad) * tiltRateRadPerS);
    return limits;
}

MoveLimits MoveLimits::withTiltShare(double tiltShare) const {
    if (!(tiltShare > 0.0 && tiltShare < 1.0) || tiltShare == kMoveTiltShare)
        return *this;
    const double tiltRad = std::asin(maxAccelerationMps2 / kRollingAccelerationMps2);
    const double rateRadPerS = maxJerkMps3 / (kRollingAccelerationMps2 * std::cos(tiltRad));
    const double scale = tiltShare / kMoveTiltShare;
    MoveLimits limits = forTilt(std::min(scale * tiltRad, 0.5 * kPi - 1e-6), scale * rateRadPerS);
    limits.feedforwardLeadS = feedforwardLeadS;
    return limits;
}

PlannedMove::PlannedMove(PathPoint from, PathPoint to, double startS, const MoveLimits& limits)
    : from_(from), to_(to), startS_(startS) {
    if (auto problem = limits.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    if (!std::isfinite(from.xM) || !std::isfinite(from.yM) || !std::isfinite(to.xM) ||
        !std::isfinite(to.yM) || !std::isfinite(startS))
        throw std::invalid_argument("a move needs finite points and start");
    lengthM_ = std::hypot(to.xM - from.xM, to.yM - from.yM);
    if (lengthM_ <= 0.0)
        return;
    double accel = limits.maxAccelerationMps2;
    const double jerk = limits.maxJerkMps3;
    double holdS = 0.0;
    if (distance(accel, jerk, 0.0) > lengthM_) {
        // Short: the acceleration never reaches its limit. Distance grows as A³, so bisect A.
        double low = 0.0, high = accel;
        for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (low + high);
            (distance(mid, jerk, 0.0) > lengthM_ ? high : low) = mid;
        }
        accel = 0.5 * (low + high);
    } else {
        double low = 0.0, high = 1.0;
        while (distance(accel, jerk, high) < lengthM_)
            high *= 2.0;
        for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (low + high);
            (distance(accel, jerk, mid) > lengthM_ ? high : low) = mid;
        }
        holdS = 0.5 * (low + high);
    }
    for (const auto& [t, j] : pieces(accel, jerk, holdS)) {
        segments_.push_back({t, j});
        durationS_ += t;
    }
}

Setpoint PlannedMove::at(double timeS) const {
    if (lengthM_ <= 0.0 || timeS >= endS())
        return {to_.xM, to_.yM};
    if (timeS <= startS_)
        return {from_.xM, from_.yM};
    double left = timeS - startS_;
    Motion m;
    for (const auto& segment : segments_) {
        const double t = std::min(left, segment.durationS);
        m = advance(m, segment.jerkMps3, t);
        left -= t;
        if (left <= 0.0)
            break;
    }
    // The profile's own rounding must not carry the ball past the target.
    const double along = std::min(m.p / lengthM_, 1.0);
    const double ux = (to_.xM - from_.xM) / lengthM_, uy = (to_.yM - from_.yM) / lengthM_;
    return {from_.xM + (to_.xM - from_.xM) * along,
            from_.yM + (to_.yM - from_.yM) * along,
            ux * m.v,
            uy * m.v,
            ux * m.a,
            uy * m.a};
}

}  // namespace ballplate::control
