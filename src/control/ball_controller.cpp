#include "ballplate/control/ball_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/control/tilt_limit.hpp"

namespace ballplate::control {
namespace {

// The tilt that gives the ball an acceleration.
double tiltForAcceleration(double accelerationMps2) {
    return std::asin(std::clamp(accelerationMps2 / kRollingAccelerationMps2, -1.0, 1.0));
}

// Feedforward (path and bias together) may use at most half the tilt budget, so the feedback
// loop always keeps room to correct.
double limitFeedforward(double tiltRad, double limitRad) {
    return std::clamp(tiltRad, -0.5 * limitRad, 0.5 * limitRad);
}

}  // namespace

BallController::BallController(const kinematics::ReachableTilt& reach, const ControllerGains& gains,
                               const EstimatorParams& estimator)
    : reach_(reach),
      limitXRad_(std::min(reach.maxTiltRad(0.5 * kPi), reach.maxTiltRad(-0.5 * kPi))),
      limitYRad_(std::min(reach.maxTiltRad(0.0), reach.maxTiltRad(kPi))),
      gains_(gains),
      x_(gains.x),
      y_(gains.y),
      estimator_(estimator, gains.estimator) {
    if (auto problem = gains.validate(); !problem.empty())
        throw std::invalid_argument(problem);
}

void BallController::setGains(const ControllerGains& gains) {
    if (auto problem = gains.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    x_.setGains(gains.x);
    y_.setGains(gains.y);
    estimator_.retune(gains.estimator);
    gains_ = gains;
}

void BallController::setTiltLimit(double limitRad) {
    if (!(limitRad > 0.0) || !std::isfinite(limitRad))
        throw std::invalid_argument("tilt limit must be positive");
    tiltLimitRad_ = limitRad;
}

void BallController::enable(const kinematics::Tilt& currentTilt, const BallMeasurement& ball,
                            const Setpoint& setpoint) {
    enabled_ = true;
    lastTilt_ = reach_.clamp(currentTilt);
    estimator_.reset();
    if (ball.seen) {
        x_.startFrom(setpoint.xM, ball.xM, lastTilt_.betaRad);
        y_.startFrom(setpoint.yM, ball.yM, -lastTilt_.alphaRad);
        lastTimeS_ = ball.timeS;
        haveLastTime_ = true;
    } else {
        x_.reset();
        y_.reset();
        haveLastTime_ = false;
    }
}

void BallController::disable() {
    enabled_ = false;
    x_.reset();
    y_.reset();
    haveLastTime_ = false;
    lastTilt_ = {};
    estimator_.reset();
}

ControlOutput BallController::update(const BallMeasurement& ball, const Setpoint& setpoint,
                                     double nowS) {
    ControlOutput out;
    out.ballSeen = ball.seen;
    if (!enabled_)
        return out;

    // Per-axis limits from the reachable set and the operator's limit; the joint clamps below
    // handle the diagonals.
    const double limitX = std::min(limitXRad_, tiltLimitRad_);
    const double limitY = std::min(limitYRad_, tiltLimitRad_);
    double ux = 0.0;
    double uy = 0.0;
    double ffX = 0.0;
    double ffY = 0.0;
    if (ball.seen) {
        out.dtS = haveLastTime_ ? ball.timeS - lastTimeS_ : 0.0;
        if (gains_.accelerationFeedforward) {
            ffX = tiltForAcceleration(setpoint.axMps2);
            ffY = tiltForAcceleration(setpoint.ayMps2);
        }
        // With the estimator the loops act on the ball as it will be when this command lands.
        double xM = ball.xM, yM = ball.yM;
        double vxMps = PidAxis::kDifferentiate, vyMps = PidAxis::kDifferentiate;
        if (estimator_.params().enabled) {
            estimator_.measure(ball);
            const EstimatedBall predicted = estimator_.predictForCommandAt(nowS);
            xM = predicted.xM;
            yM = predicted.yM;
            vxMps = predicted.vxMps;
            vyMps = predicted.vyMps;
            if (estimator_.params().cancelBias) {
                // Tilt against the offset the plate adds by itself (disturbance observer).
                ffX += tiltForAcceleration(-predicted.biasXMps2);
                ffY += tiltForAcceleration(-predicted.biasYMps2);
            }
        }
        ffX = limitFeedforward(ffX, limitX);
        ffY = limitFeedforward(ffY, limitY);
        ux = ffX +
             x_.update(setpoint.xM, setpoint.vxMps, xM, out.dtS, limitX - std::abs(ffX), vxMps);
        uy = ffY +
             y_.update(setpoint.yM, setpoint.vyMps, yM, out.dtS, limitY - std::abs(ffY), vyMps);
        lastTimeS_ = ball.timeS;
        haveLastTime_ = true;
    } else {
        ux = x_.updateWithoutMeasurement(limitX);
        uy = y_.updateWithoutMeasurement(limitY);
        haveLastTime_ = false;
    }

    const kinematics::Tilt wanted{-uy, ux};
    out.tilt = reach_.clamp(limitMagnitude(wanted, tiltLimitRad_));
    out.saturated = std::abs(out.tilt.alphaRad - wanted.alphaRad) > 1e-12 ||
                    std::abs(out.tilt.betaRad - wanted.betaRad) > 1e-12;
    x_.applied(out.tilt.betaRad - ffX);
    y_.applied(-out.tilt.alphaRad - ffY);
    estimator_.commandSent(nowS, out.tilt);
    lastTilt_ = out.tilt;
    return out;
}

}  // namespace ballplate::control
