#pragma once

#include <optional>
#include <string>

#include "ballplate/control/estimator_tuning.hpp"
#include "ballplate/control/move_planner.hpp"

namespace ballplate::control {

/// One axis's PID gains in SI: radians of tilt per metre of error (and per m·s, and s/m).
/// Positive gains restore: the controller tilts the plate so the ball rolls toward the setpoint.
struct PidGains {
    double kpRadPerM = 0.0;
    double kiRadPerMS = 0.0;
    double kdRadSPerM = 0.0;
    double derivativeFilterS = 0.0;  ///< time constant of the first-order derivative filter

    /// Gains as operators give them: deg/cm, deg/(cm·s), deg·s/cm.
    static PidGains fromOperatorUnits(double kpDegPerCm, double kiDegPerCmS, double kdDegSPerCm,
                                      double derivativeFilterS);
    double kpDegPerCm() const;
    double kiDegPerCmS() const;
    double kdDegSPerCm() const;

    /// Empty when usable, otherwise what is wrong (negative, not finite, filter out of range).
    std::string validate() const;

    bool operator==(const PidGains&) const = default;
};

/// The gains of both axes, whether the trajectory's acceleration is fed forward, the ball
/// estimator's tuning (how far ahead it predicts, how much it trusts the model), how briskly
/// a planned move's tilt may turn and how fast any command may turn.
struct ControllerGains {
    PidGains x;
    PidGains y;
    bool accelerationFeedforward = true;
    EstimatorTuning estimator;
    /// How far a planned move's tilt may turn over one loop delay (MoveLimits::forLoopDelay):
    /// a slow camera with play overshoots less with a gentler turn, which the tuner may choose.
    double moveTiltPerLoopDelayRad = kMoveTiltPerLoopDelayRad;
    /// How much of the tilt limit a planned move's own acceleration takes (at half that share of
    /// the servos' speed; MoveLimits::withTiltShare): bolder moves are sooner on a rig the loop
    /// knows well and overshoot on one it does not, which the tuner may weigh.
    double moveTiltShare = kMoveTiltShare;
    /// The fastest the commanded tilt may turn: the servos' own speed, so that every command is
    /// one the plate can follow and the estimator's model of it holds (a servo slower than its
    /// commands lags them, and a stiff loop then rings until the ball leaves). None: no limit.
    std::optional<double> tiltRateLimitRadPerS = std::nullopt;

    /// Empty when usable, otherwise what is wrong, naming the axis.
    std::string validate() const;
    /// The rig's move limits (MoveLimits::forRig) as these gains shape them for a loop whose
    /// delay is `loopDelayS`: their tilt share, then their turn per loop delay.
    MoveLimits movesFor(const MoveLimits& rigLimits, double loopDelayS) const;

    bool operator==(const ControllerGains&) const = default;
};

/// The defaults tuned on the digital twin (docs/control.md: `ballplate sim --scenario step`).
ControllerGains defaultControllerGains();

/// The thesis rig's hand-tuned gains: Kp 0.32 deg/cm, Ki 0.09 deg/(cm·s), Kd 0.40 deg·s/cm.
ControllerGains thesisControllerGains();

}  // namespace ballplate::control
