#include "ballplate/control/ball_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "ballplate/common/rolling_ball.hpp"

namespace ballplate::control {
namespace {

// The tilt that gives the ball an acceleration.
double tiltForAcceleration(double accelerationMps2) {
    return std::asin(std::clamp(accelerationMps2 / kRollingAccelerationMps2, -1.0, 1.0));
}

// Feedforward (path and bias together) may use at most half the tilt budget, or a bolder
// move's share, so the feedback loop always keeps room to correct (planned moves ask for all
// of their share).
double limitFeedforward(double tiltRad, double limitRad, double moveTiltShare) {
    const double share = std::max(kMoveTiltShare, moveTiltShare);
    return std::clamp(tiltRad, -share * limitRad, share * limitRad);
}

// A ball held at a point: within this of it for this long. The band is five noise widths
// (0.3 mm) and well inside the 5 mm a step is settled by. A rig with gear play holds its ball
// only by the tilt's jitter, which a slow drift calms: the plate then floats in the play and the
// ball wanders out. Within 1.5 mm for 2 s keeps that rig's ball held as before (a longer wait
// at the point, on the rigs drawn with play), at 1 s or 2 mm some of them wandered past 5 mm.
constexpr double kHeldBandM = 0.0015;
constexpr double kHeldForS = 2.0;
// While a path's laps are learnt on a commissioned rig (its file holds each servo's play and how
// its ball slows), the learner takes what repeats round the lap, so the offset estimate needs to
// keep up only with what does not, and a slower drift turns less camera noise into tilt. How much
// less depends on the camera: over 80 drawn rigs commissioned (tuning population seeds
// 2026-2029), laps 4-20 of the 8 cm circle, the drift that served a rig best was none below
// about 40 fps, 0.15 of it near 65 fps and half from 85 fps on (with none, a 105 fps rig went 0.73
// -> 1.11 mm; with half, a 28 fps one 0.49 -> 0.80). Half, scaled by the cube of the rate over
// 90 fps (a fiftieth at 30), took those rigs' mean 0.70 -> 0.65 mm (closer on 84 of 120 runs of
// circle and figure-eight, at worst 17 % further) and the default twin's circle 0.44 -> 0.33 mm.
// With the shipped file a rig's unknown play and slowing are what the offset must chase, so this
// waits for commissioning.
constexpr double kLearntPathMostBiasDriftShare = 0.5;
// What is left of a learnt path's error on a commissioned rig is camera noise, which reaches the
// tilt mostly through the ball's rate: the estimator then trusts the ball model twice as much
// and the rate is filtered over at least 30 ms. Over 120 drawn rigs commissioned (population
// seeds 2026-2028, circle and figure-eight, laps 4-20) that took the mean 0.61 -> 0.58 mm,
// closer on 101 of the 120 runs, at worst 19 % further; of the shares and filters tried (0.3-1
// of the noise, 10-40 ms) it was best over the six sets. With the shipped file the rig's play and
// slowing are not known to the model and this costs (20 drawn rigs' mean 1.45 -> 1.84 mm).
constexpr double kLearntPathAccelerationNoiseShare = 0.5;
constexpr double kLearntPathLeastDerivativeFilterS = 0.03;
constexpr double kLearntPathFullDriftFps = 90.0;

double learntPathBiasDriftShare(double frameIntervalS) {
    const double rateShare = std::min(1.0, 1.0 / (frameIntervalS * kLearntPathFullDriftFps));
    return kLearntPathMostBiasDriftShare * rateShare * rateShare * rateShare;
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
      estimator_(estimator, gains.estimator),
      hold_(kHeldBandM, kHeldForS) {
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

void BallController::setMoveLimits(const std::optional<MoveLimits>& limits) {
    if (limits) {
        if (auto problem = limits->validate(); !problem.empty())
            throw std::invalid_argument(problem);
    }
    moveLimits_ = limits;
    move_.reset();
    stream_.clear();
}

namespace {

constexpr double kShortestMoveM = 0.002;

bool isFixedPoint(const Setpoint& s) {
    return s.vxMps == 0.0 && s.vyMps == 0.0 && s.axMps2 == 0.0 && s.ayMps2 == 0.0;
}

bool sameTarget(const MovePlan& move, const Setpoint& target) {
    return std::abs(move.to().xM - target.xM) < 1e-9 && std::abs(move.to().yM - target.yM) < 1e-9;
}

}  // namespace

StreamFollower::Loop BallController::streamLoop() const {
    // As gentle as the loop's delay asks (the latest frame's age and the commands' delay).
    return {commandIntervalS_, gains_.movesFor(*moveLimits_, loopDelayS_)};
}

Setpoint BallController::referenceAt(const Setpoint& target, double timeS) const {
    if (stream_.following() && isFixedPoint(target))
        return stream_.at(timeS, streamLoop());
    if (move_ && isFixedPoint(target) && sameTarget(*move_, target))
        return move_->at(timeS);
    return target;
}

Setpoint BallController::plan(const BallMeasurement& ball, const Setpoint& target, double nowS) {
    if (!moveLimits_ || !isFixedPoint(target)) {
        move_.reset();
        stream_.clear();
        return target;
    }
    const double aimS = nowS + setpointLeadS();
    const PathPoint point{target.xM, target.yM};
    const StreamFollower::Loop loop = streamLoop();
    const MoveLimits& limits = loop.limits;
    // Where a stream's path had got to, before this point changes it.
    const std::optional<Setpoint> streamed =
        stream_.following() ? std::optional<Setpoint>(stream_.at(nowS, loop)) : std::nullopt;
    if (stream_.note(point, aimS, loop, move_)) {
        move_.reset();
        return stream_.at(aimS, loop);
    }
    if (streamed) {
        // The stream stopped: the stop already under way goes on. Or it jumped: stop from where
        // its path was going, then make for the point.
        if (std::optional<MovePlan> stop = stream_.stopUnderWay())
            move_ = std::move(stop);
        else
            move_ = MovePlan::fromMotion(*streamed, point, nowS, limits);
    } else if (move_ && !sameTarget(*move_, target)) {
        // Mid-move or after it: from where the setpoint is going, keeping its speed.
        move_->retarget(point, nowS, limits);
    } else if (!move_) {
        // From the ball when nothing was planned yet (or the target if it is not seen).
        PathPoint from = ball.seen ? PathPoint{ball.xM, ball.yM} : point;
        // A move shorter than a few camera noise widths is no move: the loops hold the target.
        if (std::hypot(target.xM - from.xM, target.yM - from.yM) < kShortestMoveM)
            from = point;
        move_.emplace(from, point, nowS, limits);
    }
    // The acceleration is fed forward earlier than the position is aimed at, by the time the
    // plate takes to reach the tilt.
    Setpoint aim = move_->at(aimS);
    const double tiltS = aimS + moveLimits_->feedforwardLeadS;
    const Setpoint ahead = move_->at(tiltS);
    aim.axMps2 = ahead.axMps2;
    aim.ayMps2 = ahead.ayMps2;
    // The plate's turn through the move's tilts acts on the ball besides gravity (see
    // EstimatorParams): it shifts it by −3/5·r·u under its raised centre, which the aim follows
    // (it is undone as the tilt returns to level), and flings it outward, which the feedforward
    // cancels. The plate makes each command as a step, so the fling is that of steps: T/(2τ)
    // times that of a smooth turn at the same rate.
    const EstimatorParams& plate = estimator_.params();
    auto tiltAt = [&](double timeS) {
        const Setpoint s = move_->at(timeS);
        return Eigen::Vector2d(tiltForAcceleration(s.axMps2), tiltForAcceleration(s.ayMps2));
    };
    constexpr double kRateStepS = 0.005;
    const Eigen::Vector2d tilt = tiltAt(tiltS);
    const Eigen::Vector2d rate =
        (tiltAt(tiltS + kRateStepS) - tiltAt(tiltS - kRateStepS)) / (2.0 * kRateStepS);
    const Eigen::Vector2d shift = plate.shiftOfStep(tilt);
    const Eigen::Vector2d shiftRate = plate.shiftOfStep(rate);
    aim.xM += shift.x();
    aim.yM += shift.y();
    aim.vxMps += shiftRate.x();
    aim.vyMps += shiftRate.y();
    // A step shorter than the servos' response (2τ) is as a smooth turn at the same rate.
    const double stepS = std::max(commandIntervalS_, 2.0 * plate.servoResponseS);
    if (stepS > 0.0) {
        const Eigen::Vector2d fling =
            plate.flingOfStep(rate * stepS, Eigen::Vector2d(ahead.xM, ahead.yM)) / stepS;
        aim.axMps2 -= fling.x();
        aim.ayMps2 -= fling.y();
    }
    return aim;
}

void BallController::watchHold(const BallMeasurement& ball, const Setpoint& target, double nowS) {
    const bool atRest = isFixedPoint(target) && !stream_.following() &&
                        (!move_ || nowS + setpointLeadS() >= move_->endS());
    const bool held =
        hold_.note(atRest, std::hypot(ball.xM - target.xM, ball.yM - target.yM), ball.timeS);
    const bool learnt = lapsLearnt_ && estimator_.params().rollingDampingPerS.has_value();
    const double share = held     ? gains_.estimator.heldBiasDriftShare
                         : learnt ? learntPathBiasDriftShare(commandIntervalS_)
                                  : 1.0;
    estimator_.setBiasDriftShare(share);
    smoothWhileLearnt(learnt);
}

void BallController::smoothWhileLearnt(bool learnt) {
    estimator_.setAccelerationNoiseShare(learnt ? kLearntPathAccelerationNoiseShare : 1.0);
    for (auto [axis, gains] : {std::pair{&x_, gains_.x}, std::pair{&y_, gains_.y}}) {
        if (learnt)
            gains.derivativeFilterS =
                std::max(gains.derivativeFilterS, kLearntPathLeastDerivativeFilterS);
        if (!(gains == axis->gains()))
            axis->setGains(gains);
    }
}

void BallController::endHold() {
    hold_.reset();
    estimator_.setBiasDriftShare(1.0);
}

void BallController::enable(const kinematics::Tilt& currentTilt, const BallMeasurement& ball,
                            const Setpoint& setpoint) {
    enabled_ = true;
    lastCommandS_.reset();
    move_.reset();
    stream_.clear();
    lastTilt_ = reach_.clamp(currentTilt);
    estimator_.reset(lastTilt_);
    hold_.reset();
    if (ball.seen) {
        // A planned move starts where the ball is: the loops start from there too.
        const bool planned = moveLimits_ && isFixedPoint(setpoint);
        x_.startFrom(planned ? ball.xM : setpoint.xM, ball.xM, lastTilt_.betaRad);
        y_.startFrom(planned ? ball.yM : setpoint.yM, ball.yM, -lastTilt_.alphaRad);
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
    lastCommandS_.reset();
    move_.reset();
    stream_.clear();
    estimator_.reset();
    hold_.reset();
}

ControlOutput BallController::update(const BallMeasurement& ball, const Setpoint& target,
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
        loopDelayS_ = std::max(0.0, nowS - ball.timeS) + setpointLeadS();
        out.dtS = haveLastTime_ ? ball.timeS - lastTimeS_ : 0.0;
        const Setpoint setpoint = plan(ball, target, nowS);
        if (gains_.accelerationFeedforward) {
            // What the setpoint's motion takes, the ball's own loss of speed made up as well.
            const double c = estimator_.params().dampingPerS();
            ffX = tiltForAcceleration(setpoint.axMps2 + c * setpoint.vxMps);
            ffY = tiltForAcceleration(setpoint.ayMps2 + c * setpoint.vyMps);
        }
        // With the estimator the loops act on the ball as it will be when this command lands.
        double xM = ball.xM, yM = ball.yM;
        double vxMps = PidAxis::kDifferentiate, vyMps = PidAxis::kDifferentiate;
        if (estimator_.params().enabled) {
            watchHold(ball, target, nowS);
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
        ffX = limitFeedforward(ffX, limitX, gains_.moveTiltShare);
        ffY = limitFeedforward(ffY, limitY, gains_.moveTiltShare);
        ux = ffX +
             x_.update(setpoint.xM, setpoint.vxMps, xM, out.dtS, limitX - std::abs(ffX), vxMps);
        uy = ffY +
             y_.update(setpoint.yM, setpoint.vyMps, yM, out.dtS, limitY - std::abs(ffY), vyMps);
        if (out.dtS > 0.0)  // smoothed: frames come at the camera's rate, give or take jitter
            commandIntervalS_ += 0.1 * (std::clamp(out.dtS, 0.005, 0.2) - commandIntervalS_);
        lastTimeS_ = ball.timeS;
        haveLastTime_ = true;
    } else {
        endHold();
        ux = x_.updateWithoutMeasurement(limitX);
        uy = y_.updateWithoutMeasurement(limitY);
        haveLastTime_ = false;
    }

    const kinematics::Tilt wanted{-uy, ux};
    out.tilt = withinLimits(wanted);
    out.saturated = std::abs(out.tilt.alphaRad - wanted.alphaRad) > 1e-12 ||
                    std::abs(out.tilt.betaRad - wanted.betaRad) > 1e-12;
    out.tilt = pacedTurn(out.tilt, nowS);
    x_.applied(out.tilt.betaRad - ffX);
    y_.applied(-out.tilt.alphaRad - ffY);
    estimator_.commandSent(nowS, out.tilt);
    lastTilt_ = out.tilt;
    lastCommandS_ = nowS;
    return out;
}

kinematics::Tilt BallController::pacedTurn(const kinematics::Tilt& tilt, double nowS) const {
    if (!gains_.tiltRateLimitRadPerS)
        return tilt;
    // Since the last command; the first after enabling, one frame (the plate was at rest).
    const double sinceS =
        lastCommandS_ ? std::clamp(nowS - *lastCommandS_, 0.0, kLongestPaceS) : commandIntervalS_;
    const double mostRad = *gains_.tiltRateLimitRadPerS * sinceS;
    const Eigen::Vector2d turn(tilt.alphaRad - lastTilt_.alphaRad,
                               tilt.betaRad - lastTilt_.betaRad);
    if (turn.norm() <= mostRad)
        return tilt;
    const Eigen::Vector2d paced = turn * (mostRad / turn.norm());
    // Between two tilts inside the limits; clamped again in case the reachable set bends there.
    return withinLimits({lastTilt_.alphaRad + paced.x(), lastTilt_.betaRad + paced.y()});
}

kinematics::Tilt BallController::withinLimits(const kinematics::Tilt& tilt) const {
    return reach_.clamp(kinematics::limitTiltFromLevel(tilt, tiltLimitRad_));
}

}  // namespace ballplate::control
