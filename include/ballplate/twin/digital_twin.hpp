#pragma once

#include <array>
#include <optional>

#include "ballplate/actuation/pca9685_timing.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/twin/ball_physics.hpp"
#include "ballplate/twin/servo_model.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::twin {

/// How servo `leg` of a twin with `params` really turns pulses into horn angles, against the
/// rig file `rig` it was built from (trim, pulse scale and offset, mounting direction).
kinematics::ServoCalibration trueServoCalibration(const config::RigConfig& rig,
                                                  const TwinParams& params, int leg);

/// The simulated rig: PCA9685 registers, three servos, the 3RRS linkage (exact FK) and the ball.
/// Time only moves forward through advanceTo(); everything is deterministic.
class DigitalTwin {
  public:
    /// A level rig (servos at the neutral angle) with the ball at rest at the centre.
    /// Throws std::invalid_argument if `params` do not validate.
    DigitalTwin(const config::RigConfig& rig, const TwinParams& params);

    /// Writes three on-times to the PCA9685 (rounded to its ticks); servos see them from their
    /// next PWM frame on.
    void writePulses(const std::array<double, 3>& pulsesUs);
    /// The PCA9685 channel the firmware drives with each servo's pulse, as its settings say
    /// (the rig file's channels until told otherwise).
    void setDriverChannels(const std::array<int, 3>& channelOfServo);
    /// Runs the physics up to `timeS` in fixed steps.
    void advanceTo(double timeS);

    double timeS() const { return timeS_; }
    const BallState& ball() const { return ball_; }
    /// Places the ball (e.g. a scenario's initial state).
    void setBall(const BallState& ball);
    /// Lifts the ball off the plate (it counts as fallen until placed again).
    void takeBallOff() { fellAtS_ = timeS_; }
    /// Adds a velocity impulse, as a finger flicking the ball.
    void pushBall(double dvxMps, double dvyMps);
    /// True while the ball's contact point is on the plate; once it falls it stays fallen.
    bool ballOnPlate() const { return !fellAtS_.has_value(); }
    std::optional<double> fellAtS() const { return fellAtS_; }

    /// The plate's current pose from the servos' horn angles.
    const kinematics::PlatePose& platePose() const { return pose_; }
    /// The horn angles γ1..γ3 (radians).
    kinematics::ServoAngles hornRad() const;
    /// The pulses written for servo 1..3 of the rig file, after tick rounding (where they land
    /// depends on how the servos are really wired: TwinParams::servoChannels).
    const std::array<double, 3>& registerPulsesUs() const { return registerUs_; }
    const actuation::Pca9685Timing& pwm() const { return pwm_; }
    const TwinParams& params() const { return params_; }
    const config::RigConfig& rig() const { return rig_; }

  private:
    void stepOnce(double dtS);
    void updatePlate(double dtS);

    config::RigConfig rig_;
    TwinParams params_;
    actuation::Pca9685Timing pwm_;
    BallPhysics physics_;
    std::array<ServoModel, 3> servos_;
    std::array<double, 3> registerUs_{};  // per servo of the rig file, as written
    std::array<int, 3> pulseSource_{};    // per real servo: whose register it reads (−1 none)
    double timeS_ = 0.0;
    double nextFrameS_ = 0.0;
    BallState ball_;
    std::optional<double> fellAtS_;
    kinematics::PlatePose pose_;
    kinematics::ServoAngles poseAngles_{};
    PlateMotion motion_;
    Eigen::Vector3d centreVelocity_ = Eigen::Vector3d::Zero();
};

}  // namespace ballplate::twin
