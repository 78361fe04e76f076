#pragma once

#include <optional>

#include "ballplate/control/ball_estimator.hpp"
#include "ballplate/control/hold_watch.hpp"
#include "ballplate/control/move_plan.hpp"
#include "ballplate/control/pid_axis.hpp"
#include "ballplate/control/pid_gains.hpp"
#include "ballplate/control/setpoint.hpp"
#include "ballplate/control/stream_follower.hpp"
#include "ballplate/kinematics/reachable_tilt.hpp"

namespace ballplate::control {

/// What one controller step decided, for plots and logs.
struct ControlOutput {
    kinematics::Tilt tilt;   ///< the command, inside the reachable set
    bool saturated = false;  ///< the reachable set cut the command short
    bool ballSeen = false;
    double dtS = 0.0;  ///< the measured time since the previous measurement
};

/// Two PID loops (x, y) turning ball position into plate tilt. Ball x is driven by β and ball
/// y by −α (R = Ry(β)·Rx(α) tips +x down for β > 0 and +y up for α > 0). The output is limited
/// to the reachable tilt set, not a square, and never NaN.
class BallController {
  public:
    /// A disabled controller; throws std::invalid_argument if gains or estimator are invalid.
    BallController(const kinematics::ReachableTilt& reach, const ControllerGains& gains,
                   const EstimatorParams& estimator = {});

    /// Swaps gains without a jump (throws std::invalid_argument if invalid).
    void setGains(const ControllerGains& gains);
    const ControllerGains& gains() const { return gains_; }
    /// The operator's limit on the tilt magnitude, applied before the PID and the estimator
    /// are told what was commanded (throws std::invalid_argument unless positive).
    void setTiltLimit(double limitRad);
    double tiltLimitRad() const { return tiltLimitRad_; }

    /// Enables from the tilt the plate has now, so the switch does not move it.
    void enable(const kinematics::Tilt& currentTilt, const BallMeasurement& ball,
                const Setpoint& setpoint);
    /// Disables and forgets all loop state.
    void disable();
    bool enabled() const { return enabled_; }

    /// One step on a new measurement, at time `nowS` (the measurement is stamped with its
    /// exposure time, so nowS − ball.timeS is the camera's latency), toward `setpoint` taken
    /// at nowS + setpointLeadS(). dt comes from the measurement timestamps. While disabled it
    /// returns level and keeps no state.
    ControlOutput update(const BallMeasurement& ball, const Setpoint& setpoint, double nowS);
    /// With limits, a change of a fixed setpoint becomes a planned move from where the setpoint
    /// is going (the first from the ball), started at the step that sees it, and fixed
    /// setpoints that keep coming (a stream) are followed as the path through them; without,
    /// the setpoint jumps. Throws std::invalid_argument if the limits are invalid.
    void setMoveLimits(const std::optional<MoveLimits>& limits);
    /// Whether the path's laps are being learnt (control::LapLearner): on a commissioned rig
    /// (the estimator's damping measured) the plate-offset estimate then drifts more slowly and
    /// the ball's rate is smoothed more, since what repeats round the lap is the learner's to
    /// take.
    void setLapsLearnt(bool learnt) { lapsLearnt_ = learnt; }
    const std::optional<MoveLimits>& moveLimits() const { return moveLimits_; }
    /// The move under way or last made, if any.
    const std::optional<MovePlan>& move() const { return move_; }
    /// Whether the ball is held at a point (the setpoint at rest, the ball close for a while):
    /// the estimator's offset then drifts by the tuning's held share.
    bool holding() const { return hold_.held(); }
    /// Whether the fixed setpoints are coming as a stream, followed as a path.
    bool following() const { return stream_.following(); }
    /// What the loops aim at for `target` at `timeS`: the planned move's setpoint while it
    /// runs toward that target, else the target itself.
    Setpoint referenceAt(const Setpoint& target, double timeS) const;

    /// How far ahead of `nowS` the setpoint passed to update() should be taken: the loops act on
    /// the ball as the estimator predicts it when the command lands, so a moving setpoint must
    /// be taken at that same instant, or the ball trails it by its speed times this lead.
    /// The loop's delay at the last measurement: how old it was when it came, plus the
    /// commands' own delay. New moves are planned as gently as it asks.
    double loopDelayS() const { return loopDelayS_; }
    double setpointLeadS() const {
        return estimator_.params().enabled ? gains_.estimator.actuationDelayS : 0.0;
    }
    /// Tells the estimator the tilt the last command really gives once rounded to servo ticks
    /// (same send time as the last update).
    void reportSentTilt(const kinematics::Tilt& tilt) { estimator_.replaceLastCommand(tilt); }

  private:
    kinematics::ReachableTilt reach_;
    double limitXRad_;  // per-axis limits from the reachable set: fixed by the rig, found once
    double limitYRad_;
    double tiltLimitRad_ = 1e9;  // none until set
    ControllerGains gains_;
    PidAxis x_;
    PidAxis y_;
    BallEstimator estimator_;
    HoldWatch hold_;
    bool enabled_ = false;
    double lastTimeS_ = 0.0;
    double commandIntervalS_ = 1.0 / 30.0;  // between measurements, hence between commands
    double loopDelayS_ = 0.0;
    bool haveLastTime_ = false;
    kinematics::Tilt lastTilt_{};
    std::optional<double> lastCommandS_;  // when lastTilt_ was sent
    // A gap this long (frames lost) paces the next command as if the servos had only this.
    static constexpr double kLongestPaceS = 0.2;
    std::optional<MoveLimits> moveLimits_;
    std::optional<MovePlan> move_;
    StreamFollower stream_;
    bool lapsLearnt_ = false;
    // The loop as the stream follower needs it at this step.
    StreamFollower::Loop streamLoop() const;
    // Lets the estimator's offset drift slowly while the ball is held at a point.
    void watchHold(const BallMeasurement& ball, const Setpoint& target, double nowS);
    // A learnt path on a commissioned rig smooths the ball's rate (see the .cpp); otherwise
    // the gains' own filter and noise.
    void smoothWhileLearnt(bool learnt);
    // `tilt` inside the operator's limit from level and the reachable set.
    kinematics::Tilt withinLimits(const kinematics::Tilt& tilt) const;
    // `tilt`, no further from the last command than the gains' tilt rate allows since it.
    kinematics::Tilt pacedTurn(const kinematics::Tilt& tilt, double nowS) const;
    // An unseen ball is not held.
    void endHold();
    // Plans a move when a fixed `target` is new; returns what the loops aim at now.
    Setpoint plan(const BallMeasurement& ball, const Setpoint& target, double nowS);
};

}  // namespace ballplate::control
