#include "ballplate/control/ball_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ballplate/common/rolling_ball.hpp"

namespace ballplate::control {
namespace {

// A ball unseen for this long is no longer tracked: the estimate restarts on the next sight.
constexpr double kMaxCoastS = 0.5;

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

void BallEstimator::reset() {
    initialised_ = false;
    commands_.clear();
}

void BallEstimator::commandSent(double sentS, const kinematics::Tilt& tilt) {
    commands_.push_back({sentS + tuning_.actuationDelayS, ballAcceleration(tilt)});
    // While the ball is unseen nothing prunes in measure(); a measurement this much later
    // starts afresh anyway, so older commands can go.
    while (commands_.size() > 1 && commands_[1].effectiveS <= sentS - kMaxCoastS)
        commands_.pop_front();
}

void BallEstimator::replaceLastCommand(const kinematics::Tilt& tilt) {
    if (!commands_.empty())
        commands_.back().accelerationMps2 = ballAcceleration(tilt);
}

Eigen::Vector2d BallEstimator::accelerationAt(double timeS) const {
    Eigen::Vector2d a = Eigen::Vector2d::Zero();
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
    while (t < t1S) {
        // Constant acceleration until the next command takes effect.
        double until = t1S;
        for (const auto& c : commands_) {
            if (c.effectiveS > t) {
                until = std::min(until, c.effectiveS);
                break;
            }
        }
        const double dt = until - t;
        const Eigen::Vector2d a = accelerationAt(t) + s.segment<2>(4);
        s.head<2>() += s.segment<2>(2) * dt + 0.5 * a * dt * dt;
        s.segment<2>(2) += a * dt;
        t = until;
    }
    return s;
}

void BallEstimator::measure(const BallMeasurement& m) {
    if (!m.seen || !std::isfinite(m.xM) || !std::isfinite(m.yM))
        return;
    const double r = params_.measurementNoiseM * params_.measurementNoiseM;
    if (!initialised_ || m.timeS - stateTimeS_ > kMaxCoastS || m.timeS < stateTimeS_) {
        const Eigen::Vector2d keptBias =
            initialised_ ? Eigen::Vector2d(state_.segment<2>(4)) : Eigen::Vector2d::Zero();
        state_ << m.xM, m.yM, 0.0, 0.0, keptBias;
        // Unknown velocity: a ball can be rolling at up to about 0.5 m/s. The plate's offset
        // (a few tenths of a degree) is kept across a loss: it belongs to the plate.
        covariance_ = Eigen::Vector3d(r, 0.25, 0.05 * 0.05).asDiagonal();
        stateTimeS_ = m.timeS;
        initialised_ = true;
    } else {
        const double dt = m.timeS - stateTimeS_;
        state_ = propagate(state_, stateTimeS_, m.timeS);
        Eigen::Matrix3d f;
        f << 1.0, dt, 0.5 * dt * dt, 0.0, 1.0, dt, 0.0, 0.0, 1.0;
        const double qa = tuning_.accelerationNoiseMps2 * tuning_.accelerationNoiseMps2;
        const double qb = tuning_.biasDriftMps2PerRootS * tuning_.biasDriftMps2PerRootS;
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
