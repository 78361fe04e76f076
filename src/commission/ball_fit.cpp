#include "ballplate/commission/ball_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "two_sided.hpp"

namespace ballplate::commission {
namespace {

constexpr double kCentreM = 0.04;
// Slow enough to stay on the plate through a roll (the fit takes the start's speed as it is).
constexpr double kSlowMps = 0.1;
constexpr double kAfterS = 0.4;
constexpr int kMinFrames = 20;
constexpr double kMaxDampingPerS = 5.0;
// The tilt turns gently so the plate's turning barely throws the ball (the centrifugal pull
// grows with the square of the turn rate).
constexpr double kTurnDegPerS = 40.0;

struct Sample {
    double timeS;
    double xM, yM;
    double gxMps2, gyMps2;      // gravity along the plate
    double alphaRad, betaRad;   // the plate's tilt
    double centreXM, centreYM;  // where the 3RRS puts the plate's centre at that tilt
};
using Roll = std::vector<Sample>;

// Gravity along the plate for R = Ry(β)·Rx(α): g·(sin β, −cos β·sin α).
Eigen::Vector2d gravityAlongPlate(const kinematics::Tilt& tilt) {
    return kGravityMps2 * Eigen::Vector2d(std::sin(tilt.betaRad),
                                          -std::cos(tilt.betaRad) * std::sin(tilt.alphaRad));
}

// One roll's responses, per frame: to a unit initial velocity (phi) and to the plate's pull at
// unit fraction (psi). Gravity is linear between frames; a turning plate also throws the
// ball's raised centre (the Euler term, −ω̇ × r·ẑ) and a moving plate centre drags the frame,
// so each change of the tilt rate or the centre's velocity between frames is a kick, in the
// same proportion as gravity, as is the centrifugal pull.
struct Responses {
    std::vector<double> phi, psiX, psiY;
};

Responses responses(const Roll& s, double c, double ballRadiusM) {
    const std::size_t n = s.size();
    Responses r{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
    double p = 0, v = 1, qx = 0, wx = 0, qy = 0, wy = 0;
    double lastAlphaRate = 0, lastBetaRate = 0, lastCentreVx = 0, lastCentreVy = 0;
    for (std::size_t k = 1; k < n; ++k) {
        const double span = s[k].timeS - s[k - 1].timeS;
        const double alphaRate = (s[k].alphaRad - s[k - 1].alphaRad) / span;
        const double betaRate = (s[k].betaRad - s[k - 1].betaRad) / span;
        const double centreVx = (s[k].centreXM - s[k - 1].centreXM) / span;
        const double centreVy = (s[k].centreYM - s[k - 1].centreYM) / span;
        wx -= ballRadiusM * (betaRate - lastBetaRate) + (centreVx - lastCentreVx);
        wy += ballRadiusM * (alphaRate - lastAlphaRate) - (centreVy - lastCentreVy);
        lastAlphaRate = alphaRate;
        lastBetaRate = betaRate;
        lastCentreVx = centreVx;
        lastCentreVy = centreVy;
        // The centrifugal pull −ω × (ω × r) at the ball as the camera saw it over the interval.
        const double x = 0.5 * (s[k].xM + s[k - 1].xM);
        const double y = 0.5 * (s[k].yM + s[k - 1].yM);
        const double spinX = betaRate * betaRate * x - alphaRate * betaRate * y;
        const double spinY = alphaRate * alphaRate * y - alphaRate * betaRate * x;
        const int steps = std::max(1, static_cast<int>(std::ceil(span / 0.001)));
        const double h = span / steps;
        for (int j = 0; j < steps; ++j) {
            const double u = (j + 0.5) / steps;
            const double gx = s[k - 1].gxMps2 + u * (s[k].gxMps2 - s[k - 1].gxMps2) + spinX;
            const double gy = s[k - 1].gyMps2 + u * (s[k].gyMps2 - s[k - 1].gyMps2) + spinY;
            p += h * v;
            v -= h * c * v;
            qx += h * wx;
            wx += h * (gx - c * wx);
            qy += h * wy;
            wy += h * (gy - c * wy);
        }
        r.phi[k] = p;
        r.psiX[k] = qx;
        r.psiY[k] = qy;
    }
    return r;
}

// For damping c, the least-squares fraction over all rolls (each with its own start position
// and velocity) and its RMS.
struct LinearFit {
    double fraction;
    double rmsM;
};

LinearFit fitFor(const std::vector<Roll>& rolls, double c, double ballRadiusM) {
    int rows = 0;
    for (const Roll& roll : rolls)
        rows += 2 * static_cast<int>(roll.size());
    const int unknowns = 4 * static_cast<int>(rolls.size()) + 1;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, unknowns);
    Eigen::VectorXd b(rows);
    int row = 0;
    for (std::size_t i = 0; i < rolls.size(); ++i) {
        const Responses r = responses(rolls[i], c, ballRadiusM);
        const int col = 4 * static_cast<int>(i);
        for (std::size_t k = 0; k < rolls[i].size(); ++k) {
            a(row, col) = 1.0;
            a(row, col + 1) = r.phi[k];
            a(row, unknowns - 1) = r.psiX[k];
            b(row++) = rolls[i][k].xM;
            a(row, col + 2) = 1.0;
            a(row, col + 3) = r.phi[k];
            a(row, unknowns - 1) = r.psiY[k];
            b(row++) = rolls[i][k].yM;
        }
    }
    const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
    return {x[unknowns - 1], std::sqrt((a * x - b).squaredNorm() / rows)};
}

Result<std::array<double, 3>> pulsesForTilt(const config::RigConfig& rig,
                                            const kinematics::Tilt& tilt) {
    // Through the reachable set, so the rig's tilt limit holds here as in every other path.
    const auto ik = rig.reachableTilt().solve(tilt);
    if (!ik)
        return Result<std::array<double, 3>>::failure(ik.error());
    return rig.servoMap().pulsesUsFor(ik.value().servoRad);
}

// Waits for the level plate to settle; whether the ball is near the centre and slow.
Result<bool> ballReadyInTheCentre(PlateProbe& probe) {
    if (const auto rest = probe.still(2 * detail::kSettleS, 3); !rest)
        return Result<bool>::failure(rest.error());
    const PlateReading a = probe.next();
    const PlateReading b = probe.next();
    if (!a.ballSeen || !b.ballSeen)
        return Result<bool>::success(false);
    const double speed =
        std::hypot(b.ballXM - a.ballXM, b.ballYM - a.ballYM) / (b.exposureS - a.exposureS);
    return Result<bool>::success(std::hypot(b.ballXM, b.ballYM) < kCentreM && speed < kSlowMps);
}

// Rolls the ball once; the frames where both the plate and the ball were seen.
Result<Roll> roll(PlateProbe& probe, const config::RigConfig& rig, const RollPlan& plan) {
    const double phases[][2] = {{plan.tiltDeg, plan.phaseS},
                                {-plan.tiltDeg, 2 * plan.phaseS},
                                {plan.tiltDeg, plan.phaseS},
                                {0.0, kAfterS}};
    Roll samples;
    const double startS = probe.nowS();
    double commandDeg = 0.0;
    double lastS = probe.nowS();
    for (const auto& phase : phases) {
        const double until = probe.nowS() + phase[1];
        while (probe.nowS() < until) {
            const double dt = probe.nowS() - lastS;
            lastS = probe.nowS();
            commandDeg += std::clamp(phase[0] - commandDeg, -kTurnDegPerS * dt, kTurnDegPerS * dt);
            const kinematics::Tilt tilt = plan.aboutX ? kinematics::Tilt{degToRad(commandDeg), 0.0}
                                                      : kinematics::Tilt{0.0, degToRad(commandDeg)};
            const auto pulses = pulsesForTilt(rig, tilt);
            if (!pulses)
                return Result<Roll>::failure("the roll's tilt: " + pulses.error());
            probe.command(pulses.value());
            const PlateReading r = probe.next();
            if (r.feedEnded)
                return Result<Roll>::failure(r.problem);
            if (!r.seen || !r.ballSeen)
                continue;
            const auto pose = kinematics::solveExactIk(rig.geometry, r.tilt, r.heightM);
            if (!pose)
                continue;
            const Eigen::Vector2d g = gravityAlongPlate(r.tilt);
            samples.push_back({r.exposureS - startS, r.ballXM, r.ballYM, g.x(), g.y(),
                               r.tilt.alphaRad, r.tilt.betaRad, pose.value().pose.xM,
                               pose.value().pose.yM});
        }
    }
    if (static_cast<int>(samples.size()) < kMinFrames)
        return Result<Roll>::failure("the ball was seen in only " + std::to_string(samples.size()) +
                                     " frames of a roll");
    return Result<Roll>::success(samples);
}

}  // namespace

std::vector<RollPlan> defaultRolls() {
    return {{false, 4.0, 0.4}, {true, 4.0, 0.4}, {false, 6.0, 0.35}, {true, 6.0, 0.35}};
}

Result<BallRoll> fitBallRoll(PlateProbe& probe, const config::RigConfig& rig,
                             const std::function<bool()>& recentre,
                             const std::vector<RollPlan>& plans) {
    const auto levelPulses = pulsesForTilt(rig, {});
    if (!levelPulses)
        return Result<BallRoll>::failure("the level pose: " + levelPulses.error());
    std::vector<Roll> rolls;
    BallRoll out;
    probe.planWork(static_cast<int>(plans.size()));
    for (const RollPlan& plan : plans) {
        probe.command(levelPulses.value());
        auto ready = ballReadyInTheCentre(probe);
        if (ready && !ready.value()) {
            if (!recentre())
                return Result<BallRoll>::failure("the ball was not put back at the centre");
            ready = ballReadyInTheCentre(probe);
        }
        if (!ready)
            return Result<BallRoll>::failure(ready.error());
        if (!ready.value())
            return Result<BallRoll>::failure(
                "put the ball at rest near the centre of the plate (within 4 cm) first");
        const auto rolled = roll(probe, rig, plan);
        probe.command(levelPulses.value());
        if (!rolled)
            return Result<BallRoll>::failure(rolled.error());
        rolls.push_back(rolled.value());
        out.frames += static_cast<int>(rolled.value().size());
        probe.unitDone();
    }
    out.rolls = static_cast<int>(rolls.size());

    // The paths are linear in the starts and the fraction for a given damping: search the
    // damping (golden section; the RMS is unimodal in it over this range).
    double lo = 0.0, hi = kMaxDampingPerS;
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int i = 0; i < 40; ++i) {
        const double c1 = hi - golden * (hi - lo);
        const double c2 = lo + golden * (hi - lo);
        if (fitFor(rolls, c1, rig.ballRadiusM).rmsM < fitFor(rolls, c2, rig.ballRadiusM).rmsM)
            hi = c2;
        else
            lo = c1;
    }
    out.dampingPerS = 0.5 * (lo + hi);
    const LinearFit fit = fitFor(rolls, out.dampingPerS, rig.ballRadiusM);
    out.rollingFraction = fit.fraction;
    out.residualM = fit.rmsM;
    return Result<BallRoll>::success(out);
}

double rigFileDampingPerS(double dampingPerS) {
    return std::clamp(dampingPerS, 0.0, 5.0);
}

config::RigConfig withRollingDampingOf(const config::RigConfig& rig, const twin::TwinParams& twin) {
    config::RigConfig file = rig;
    file.rollingDampingPerS = rigFileDampingPerS(twin.rollingDampingPerS);
    return file;
}

}  // namespace ballplate::commission
