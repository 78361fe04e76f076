#include "ballplate/control/pid_gains.hpp"

#include <cmath>

#include "ballplate/common/units.hpp"

namespace ballplate::control {
namespace {

// 1 deg/cm = (π/180) rad per 0.01 m.
constexpr double kRadPerMPerDegPerCm = kPi / 180.0 / 0.01;

std::string checkGain(const char* name, double value) {
    if (!std::isfinite(value))
        return std::string(name) + " is not finite";
    if (value < 0.0) {
        return std::string(name) + " is negative; gains are positive and always restore the ball";
    }
    // Beyond this a millimetre of camera noise already asks for the whole tilt: not a gain,
    // a typo (the tuner's designs stay far below it).
    constexpr double kMostDegPerCm = 50.0;
    if (value > kMostDegPerCm * kRadPerMPerDegPerCm)
        return std::string(name) + " is above 50 deg/cm (in its unit): no rig balances with that";
    return {};
}

}  // namespace

PidGains PidGains::fromOperatorUnits(double kpDegPerCm, double kiDegPerCmS, double kdDegSPerCm,
                                     double derivativeFilterS) {
    return {kpDegPerCm * kRadPerMPerDegPerCm, kiDegPerCmS * kRadPerMPerDegPerCm,
            kdDegSPerCm * kRadPerMPerDegPerCm, derivativeFilterS};
}

double PidGains::kpDegPerCm() const {
    return kpRadPerM / kRadPerMPerDegPerCm;
}
double PidGains::kiDegPerCmS() const {
    return kiRadPerMS / kRadPerMPerDegPerCm;
}
double PidGains::kdDegSPerCm() const {
    return kdRadSPerM / kRadPerMPerDegPerCm;
}

std::string PidGains::validate() const {
    for (const auto& problem :
         {checkGain("Kp", kpRadPerM), checkGain("Ki", kiRadPerMS), checkGain("Kd", kdRadSPerM)}) {
        if (!problem.empty())
            return problem;
    }
    if (!std::isfinite(derivativeFilterS) || derivativeFilterS < 0.0 || derivativeFilterS > 1.0) {
        return "derivative filter time constant must be 0..1 s";
    }
    return {};
}

namespace {

constexpr double kLeastMoveTiltRad = degToRad(0.5);
constexpr double kMostMoveTiltRad = degToRad(20.0);
// A quarter of the tilt keeps for the feedback loop at the most; under a fifth is no move.
constexpr double kLeastMoveTiltShare = 0.2;
constexpr double kMostMoveTiltShare = 0.75;
// The twin's span of servo speeds; outside it, a typo.
constexpr double kLeastTiltRateRadPerS = degToRad(10.0);
constexpr double kMostTiltRateRadPerS = degToRad(5000.0);

}  // namespace

std::string ControllerGains::validate() const {
    if (auto problem = x.validate(); !problem.empty())
        return "x axis: " + problem;
    if (auto problem = y.validate(); !problem.empty())
        return "y axis: " + problem;
    if (auto problem = estimator.validate(); !problem.empty())
        return "estimator: " + problem;
    if (!std::isfinite(moveTiltPerLoopDelayRad) || moveTiltPerLoopDelayRad < kLeastMoveTiltRad ||
        moveTiltPerLoopDelayRad > kMostMoveTiltRad)
        return "a move's tilt per loop delay must be 0.5..20 deg";
    if (!std::isfinite(moveTiltShare) || moveTiltShare < kLeastMoveTiltShare ||
        moveTiltShare > kMostMoveTiltShare)
        return "a move's share of the tilt must be 20..75 %";
    if (tiltRateLimitRadPerS &&
        (!std::isfinite(*tiltRateLimitRadPerS) || *tiltRateLimitRadPerS < kLeastTiltRateRadPerS ||
         *tiltRateLimitRadPerS > kMostTiltRateRadPerS))
        return "the tilt rate limit must be 10..5000 deg/s";
    return {};
}

MoveLimits ControllerGains::movesFor(const MoveLimits& rigLimits, double loopDelayS) const {
    return rigLimits.withTiltShare(moveTiltShare).forLoopDelay(loopDelayS, moveTiltPerLoopDelayRad);
}

ControllerGains defaultControllerGains() {
    // Tuned on the twin with its default parameters (see docs/control.md); no integral: the
    // estimator's bias term removes steady offsets without the integrator's wind-up on large steps.
    const PidGains axis = PidGains::fromOperatorUnits(1.40, 0.0, 0.70, 0.01);
    return {axis, axis, true, EstimatorTuning{}};
}

ControllerGains thesisControllerGains() {
    const PidGains axis = PidGains::fromOperatorUnits(0.32, 0.09, 0.40, 0.03);
    return {axis, axis, false, EstimatorTuning{}};
}

}  // namespace ballplate::control
