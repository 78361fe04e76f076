#pragma once

#include <deque>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "ballplate/control/estimator_tuning.hpp"
#include "ballplate/control/setpoint.hpp"
#include "ballplate/kinematics/plate_pose.hpp"

namespace ballplate::control {

/// Settings of the ball state estimator.
struct EstimatorParams {
    bool enabled = true;                ///< false: the PID differentiates raw measurements
    double measurementNoiseM = 0.0003;  ///< standard deviation of one ball measurement
    bool cancelBias = true;             ///< tilt against the learnt offset (disturbance observer)
    /// How long the plate takes to settle on a new tilt (the servos' own loop). Each command is
    /// a tilt step Δ the plate makes at first at Δ/τ, and the turn flings an off-centre ball at
    /// p outward by 3/5·Δ·(Δ·p)/(2τ) of velocity (the centrifugal term over the step). 0: no
    /// such term.
    double servoResponseS = 0.015;
    /// The ball's centre above the plate: a tilt step Δ shifts the ball by −3/5·r·Δ (the plate
    /// turns under its raised centre), undone as the tilt goes back.
    double ballRadiusM = 0.020;
    /// The ball's own loss of speed rolling on the plate: −this·v of acceleration (per second),
    /// when measured (commissioning's ball step, which also finds each servo's play: the model
    /// then leaves the offset estimate little of the ball's motion); taken as 0 when not.
    std::optional<double> rollingDampingPerS;
    /// The damping the model uses: the measured one, or none.
    double dampingPerS() const { return rollingDampingPerS.value_or(0.0); }

    /// The velocity a tilt step `stepRad` (the (β, −α) change) flings a ball at `positionM`
    /// by: 3/5·Δ·(Δ·p)/(2τ); none when servoResponseS is 0.
    Eigen::Vector2d flingOfStep(const Eigen::Vector2d& stepRad,
                                const Eigen::Vector2d& positionM) const;
    /// The shift a tilt step gives the ball under its raised centre: −3/5·r·Δ.
    Eigen::Vector2d shiftOfStep(const Eigen::Vector2d& stepRad) const;

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;
};

/// The estimated ball state at some instant, in plate metres.
struct EstimatedBall {
    bool valid = false;
    double xM = 0.0;
    double yM = 0.0;
    double vxMps = 0.0;
    double vyMps = 0.0;
    double biasXMps2 = 0.0;  ///< ball acceleration the commands do not explain (level error,
    double biasYMps2 = 0.0;  ///< servo trim, quantisation): what the plate really adds
};

/// A Kalman filter per axis on (position, velocity, acceleration bias), driven by the ball model
/// (a = 3/5·g·sin θ) and the tilt commands already sent. The bias learns what the commands do
/// not explain: a plate that is not quite level where the servos rest. Measurements are fused at
/// their exposure time; the state is then predicted forward through the known delays, so the
/// controller acts on where the ball will be when its command reaches the plate, not where the
/// camera saw it.
class BallEstimator {
  public:
    /// An estimator with validated `params` and `tuning` (throws std::invalid_argument
    /// otherwise).
    explicit BallEstimator(const EstimatorParams& params, const EstimatorTuning& tuning = {});

    /// Changes the tuning from now on: the delay for commands sent from now, the noise for the
    /// next steps (throws std::invalid_argument if invalid).
    void retune(const EstimatorTuning& tuning);
    const EstimatorTuning& tuning() const { return tuning_; }
    /// Scales the tuning's bias drift from the next measurement on (1: as tuned; a held ball's
    /// offset changes more slowly than a moving one's). Throws std::invalid_argument unless
    /// the share is within 0..1.
    void setBiasDriftShare(double share);
    double biasDriftShare() const { return biasDriftShare_; }
    /// Scales the tuning's unmodelled acceleration from the next measurement on (1: as tuned;
    /// less trusts the ball model more and passes less camera noise on). Throws
    /// std::invalid_argument unless the share is within (0, 1].
    void setAccelerationNoiseShare(double share);
    double accelerationNoiseShare() const { return accelerationNoiseShare_; }

    /// Forgets the state, the command history and any shares of the drift and noise; the plate
    /// holds `tiltInForce` until the first command sent from now on takes effect.
    void reset(const kinematics::Tilt& tiltInForce = {});
    /// Records a tilt command sent at `sentS`; it moves the plate the tuning's delay later.
    void commandSent(double sentS, const kinematics::Tilt& tilt);
    /// Replaces the tilt of the most recent command (e.g. with what its rounded ticks give).
    void replaceLastCommand(const kinematics::Tilt& tilt);
    /// Commands kept for propagation (bounded: about half a second of them).
    std::size_t commandsKept() const { return commands_.size(); }
    /// Fuses a measurement (ignored if not seen; the estimate then coasts). The first one after
    /// a reset starts the offset at what the plate's seen tilt says, when it carries one, the
    /// plate is still and the offset is more than one frame's pose error can make.
    void measure(const BallMeasurement& measurement);
    /// The state predicted at `timeS` (not before the last measurement) from commands so far.
    EstimatedBall predictAt(double timeS) const;
    /// The state predicted for when a command sent at `nowS` takes effect.
    EstimatedBall predictForCommandAt(double nowS) const {
        return predictAt(nowS + tuning_.actuationDelayS);
    }
    const EstimatorParams& params() const { return params_; }

  private:
    using State = Eigen::Matrix<double, 6, 1>;  // x, y, vx, vy, bias x, bias y
    struct Command {
        double effectiveS;
        Eigen::Vector2d accelerationMps2;  // ball acceleration (x, y) this tilt produces
        Eigen::Vector2d tiltRad;           // (β, −α): the tilts that drive x and y
        Eigen::Vector2d stepRad;           // the change from the command before
    };
    Command makeCommand(double effectiveS, const kinematics::Tilt& tilt,
                        const Eigen::Vector2d& previousRad) const;
    // What the plate's step onto `c` does to the ball's position and velocity in `s`.
    void applyStep(const Command& c, State& s) const;
    // Moves `state` from t0 to t1 through the commands in force.
    State propagate(const State& state, double t0S, double t1S) const;
    Eigen::Vector2d accelerationAt(double timeS) const;
    // The offset a still plate's seen tilt shows against the command in force at `m`'s
    // exposure; zero when it cannot tell (see measure()).
    Eigen::Vector2d seenOffsetMps2(const BallMeasurement& m) const;

    EstimatorParams params_;
    EstimatorTuning tuning_;
    double biasDriftShare_ = 1.0;
    double accelerationNoiseShare_ = 1.0;
    double heldFromBiasVariance_ = 0.0;  // the offset's variance as a hold began
    bool initialised_ = false;
    double stateTimeS_ = 0.0;
    State state_ = State::Zero();
    Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();  // per axis; the same for both
    std::deque<Command> commands_;
    Eigen::Vector2d restingAccelerationMps2_ = Eigen::Vector2d::Zero();  // before any command
};

}  // namespace ballplate::control
