#include "ballplate/control/ball_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/common/units.hpp"

namespace ballplate::control {
namespace {

// A ball unseen for this long is no longer tracked: the estimate restarts on the next sight.
constexpr double kMaxCoastS = 0.5;
// What the plate may add before the bias has been learnt, as a prior: horns off by ±1.5° tilt
// the level plate by about as much, and 0.08 m/s² (0.8°) lets the bias learn that within the
// first move without taking a fast move's transients for an offset (0.15 did, under 100 ms of
// camera latency; 0.05 learnt the horns' offset too late for a 1.2 s step).
constexpr double kInitialBiasMps2 = 0.08;
// A plate seen tilted against level at the first sight starts the offset there, where the tilt
// is more than one frame's pose error reaches (plate normal error p95 0.25°, worst 0.31° on the
// independent frames; docs/vision.md) and less than a plate the rig file calls level can have
// (horns a few degrees off). Below, the prior covers it; above, the level reference is wrong.
constexpr double kLeastSeenOffsetRad = degToRad(0.5);
constexpr double kMostSeenOffsetRad = degToRad(4.0);
// The plate is still when its last command took effect this long before the exposure (the
// servos settle on a step in a few of their 15 ms time constants).
constexpr double kStillAfterS = 0.1;

Eigen::Vector2d ballAcceleration(const kinematics::Tilt& tilt) {
    // R = Ry(β)·Rx(α): +β rolls the ball toward +x, +α toward −y.
    return {kRollingAccelerationMps2 * std::sin(tilt.betaRad),
            -kRollingAccelerationMps2 * std::sin(tilt.alphaRad) * std::cos(tilt.betaRad)};
}

}  // namespace

std::string EstimatorParams::validate() const {
    if (!std::isfinite(measurementNoiseM) || measurementNoiseM <= 0.0) {
        return "measurement noise must be > 0";
    }
    if (!std::isfinite(servoResponseS) || servoResponseS < 0.0 || servoResponseS > 0.2)
        return "servo response must be 0..0.2 s";
    if (!std::isfinite(ballRadiusM) || ballRadiusM < 0.0 || ballRadiusM > 0.1)
        return "ball radius must be 0..0.1 m";
    if (rollingDampingPerS && (!std::isfinite(*rollingDampingPerS) || *rollingDampingPerS < 0.0 ||
                               *rollingDampingPerS > 5.0))
        return "rolling damping must be 0..5 /s";
    return {};
}

BallEstimator::BallEstimator(const EstimatorParams& params, const EstimatorTuning& tuning)
    : params_(params) {
    if (auto problem = params.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    retune(tuning);
}

void BallEstimator::retune(const EstimatorTuning& tuning) {
    if (auto problem = tuning.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    tuning_ = tuning;
}

void BallEstimator::setBiasDriftShare(double share) {
    if (!(share >= 0.0 && share <= 1.0))
        throw std::invalid_argument("bias drift share must be 0..1");
    // Out of a hold the offset may have changed while it was learnt slowly: it is as uncertain
    // again as when the hold began, or the shrunk variance would learn the change late.
    if (biasDriftShare_ == 1.0 && share < 1.0)
        heldFromBiasVariance_ = covariance_(2, 2);
    else if (biasDriftShare_ < 1.0 && share == 1.0)
        covariance_(2, 2) = std::max(covariance_(2, 2), heldFromBiasVariance_);
    biasDriftShare_ = share;
}

void BallEstimator::setAccelerationNoiseShare(double share) {
    if (!(share > 0.0 && share <= 1.0))
        throw std::invalid_argument("acceleration noise share must be within (0, 1]");
    accelerationNoiseShare_ = share;
}

void BallEstimator::reset(const kinematics::Tilt& tiltInForce) {
    initialised_ = false;
    biasDriftShare_ = 1.0;
    accelerationNoiseShare_ = 1.0;
    commands_.clear();
    restingAccelerationMps2_ = ballAcceleration(tiltInForce);
}

BallEstimator::Command BallEstimator::makeCommand(double effectiveS, const kinematics::Tilt& tilt,
                                                  const Eigen::Vector2d& previousRad) const {
    const Eigen::Vector2d tiltRad(tilt.betaRad, -tilt.alphaRad);
    return {effectiveS, ballAcceleration(tilt), tiltRad, tiltRad - previousRad};
}

Eigen::Vector2d EstimatorParams::flingOfStep(const Eigen::Vector2d& stepRad,
                                             const Eigen::Vector2d& positionM) const {
    // The plate turns by Δ at Δ/τ·e^(−t/τ): ∫ω·ωᵀ dt = Δ·Δᵀ/(2τ), through which the centrifugal
    // acceleration ω(ω·p) acts.
    if (servoResponseS <= 0.0)
        return Eigen::Vector2d::Zero();
    return kHollowBallRollingFraction * stepRad * stepRad.dot(positionM) / (2.0 * servoResponseS);
}

Eigen::Vector2d EstimatorParams::shiftOfStep(const Eigen::Vector2d& stepRad) const {
    return -kHollowBallRollingFraction * ballRadiusM * stepRad;
}

void BallEstimator::applyStep(const Command& c, State& s) const {
    s.segment<2>(2) += params_.flingOfStep(c.stepRad, s.head<2>());
    s.head<2>() += params_.shiftOfStep(c.stepRad);
}

void BallEstimator::commandSent(double sentS, const kinematics::Tilt& tilt) {
    const Eigen::Vector2d previous = commands_.empty()
                                         ? Eigen::Vector2d(tilt.betaRad, -tilt.alphaRad)
                                         : commands_.back().tiltRad;
    commands_.push_back(makeCommand(sentS + tuning_.actuationDelayS, tilt, previous));
    // While the ball is unseen nothing prunes in measure(); a measurement this much later
    // starts afresh anyway, so older commands can go.
    while (commands_.size() > 1 && commands_[1].effectiveS <= sentS - kMaxCoastS)
        commands_.pop_front();
}

void BallEstimator::replaceLastCommand(const kinematics::Tilt& tilt) {
    if (commands_.empty())
        return;
    Command& last = commands_.back();
    last = makeCommand(last.effectiveS, tilt, last.tiltRad - last.stepRad);
}

Eigen::Vector2d BallEstimator::accelerationAt(double timeS) const {
    Eigen::Vector2d a = restingAccelerationMps2_;
    for (const auto& c : commands_) {
        if (c.effectiveS > timeS)
            break;
        a = c.accelerationMps2;
    }
    return a;
}

BallEstimator::State BallEstimator::propagate(const State& state, double t0S, double t1S) const {
    State s = state;
    double t = t0S;
    const double c = params_.dampingPerS();
    auto coast = [&](double untilS) {  // the command's acceleration until the next one
        const double dt = untilS - t;
        const Eigen::Vector2d a = accelerationAt(t) + s.segment<2>(4);
        // v' = a − c·v, solved exactly: v relaxes toward a/c at the rate c. Where c·dt is
        // tiny the closed form cancels; its series is then within 2e-9 of it.
        const double cdt = c * dt;
        const bool tiny = cdt < 1e-4;
        const double keptS = tiny ? dt * (1.0 - 0.5 * cdt) : -std::expm1(-cdt) / c;
        const double pushedS2 = tiny ? 0.5 * dt * dt * (1.0 - cdt / 3.0) : (dt - keptS) / c;
        const Eigen::Vector2d v0 = s.segment<2>(2);
        s.head<2>() += v0 * keptS + a * pushedS2;
        s.segment<2>(2) = v0 * (1.0 - c * keptS) + a * keptS;
        t = untilS;
    };
    for (const auto& c : commands_) {
        if (c.effectiveS <= t0S)
            continue;
        if (c.effectiveS > t1S)
            break;
        coast(c.effectiveS);
        applyStep(c, s);
    }
    coast(t1S);
    return s;
}

Eigen::Vector2d BallEstimator::seenOffsetMps2(const BallMeasurement& m) const {
    if (!m.plateTilt || !std::isfinite(m.plateTilt->alphaRad) ||
        !std::isfinite(m.plateTilt->betaRad))
        return Eigen::Vector2d::Zero();
    for (const auto& c : commands_) {
        if (c.effectiveS > m.timeS - kStillAfterS && c.effectiveS <= m.timeS)
            return Eigen::Vector2d::Zero();  // the plate may still be turning
    }
    const Eigen::Vector2d offset = ballAcceleration(*m.plateTilt) - accelerationAt(m.timeS);
    const double offsetRad = std::asin(std::min(1.0, offset.norm() / kRollingAccelerationMps2));
    if (offsetRad < kLeastSeenOffsetRad || offsetRad > kMostSeenOffsetRad)
        return Eigen::Vector2d::Zero();
    return offset;
}

void BallEstimator::measure(const BallMeasurement& m) {
    if (!m.seen || !std::isfinite(m.xM) || !std::isfinite(m.yM))
        return;
    const double r = params_.measurementNoiseM * params_.measurementNoiseM;
    if (!initialised_ || m.timeS - stateTimeS_ > kMaxCoastS || m.timeS < stateTimeS_) {
        const Eigen::Vector2d keptBias =
            initialised_ ? Eigen::Vector2d(state_.segment<2>(4)) : seenOffsetMps2(m);
        state_ << m.xM, m.yM, 0.0, 0.0, keptBias;
        // Unknown velocity: a ball can be rolling at up to about 0.5 m/s. The plate's offset
        // (a few tenths of a degree) is kept across a loss: it belongs to the plate.
        covariance_ = Eigen::Vector3d(r, 0.25, kInitialBiasMps2 * kInitialBiasMps2).asDiagonal();
        stateTimeS_ = m.timeS;
        initialised_ = true;
    } else {
        const double dt = m.timeS - stateTimeS_;
        state_ = propagate(state_, stateTimeS_, m.timeS);
        Eigen::Matrix3d f;
        const double c = params_.dampingPerS();
        f << 1.0, dt - 0.5 * c * dt * dt, 0.5 * dt * dt, 0.0, 1.0 - c * dt, dt, 0.0, 0.0, 1.0;
        const double a = accelerationNoiseShare_ * tuning_.accelerationNoiseMps2;
        const double qa = a * a;
        const double drift = biasDriftShare_ * tuning_.biasDriftMps2PerRootS;
        const double qb = drift * drift;
        Eigen::Matrix3d noise = Eigen::Matrix3d::Zero();
        noise.topLeftCorner<2, 2>() << qa * std::pow(dt, 4) / 4.0, qa * std::pow(dt, 3) / 2.0,
            qa * std::pow(dt, 3) / 2.0, qa * dt * dt;
        noise(2, 2) = qb * dt;
        covariance_ = f * covariance_ * f.transpose() + noise;
        // Scalar update, H = [1 0 0], applied to both axes with the shared covariance.
        const Eigen::Vector3d gain = covariance_.col(0) / (covariance_(0, 0) + r);
        const Eigen::Vector2d innovation(m.xM - state_[0], m.yM - state_[1]);
        for (int k = 0; k < 3; ++k)
            state_.segment<2>(2 * k) += gain[k] * innovation;
        covariance_ -= gain * covariance_.row(0);
        stateTimeS_ = m.timeS;
    }
    // Commands that took effect before the previous one in force are no longer needed.
    while (commands_.size() > 1 && commands_[1].effectiveS <= stateTimeS_)
        commands_.pop_front();
}

EstimatedBall BallEstimator::predictAt(double timeS) const {
    if (!initialised_)
        return {};
    const State s = propagate(state_, stateTimeS_, std::max(timeS, stateTimeS_));
    return {true, s[0], s[1], s[2], s[3], s[4], s[5]};
}

}  // namespace ballplate::control
