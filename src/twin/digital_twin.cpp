#include "ballplate/twin/digital_twin.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "ballplate/kinematics/forward_kinematics.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::twin {
namespace {

const TwinParams& validated(const TwinParams& params) {
    if (auto problem = params.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    return params;
}

kinematics::ServoCalibration trueCalibration(const config::RigConfig& rig, const TwinParams& params,
                                             int leg) {
    kinematics::ServoCalibration truth = rig.servos[leg];
    truth.hornLevelDeg += params.servoTrimErrorDeg[leg];
    return truth;
}

// The neutral pulse as the PCA9685 really outputs it after rounding to its ticks.
double neutralPulseUs(const config::RigConfig& rig, const actuation::Pca9685Timing& pwm, int leg) {
    const auto level = kinematics::solveExactIk(rig.geometry, {}, rig.geometry.neutralHeightM);
    return pwm.quantizedUs(rig.servoMap().pulseUsFor(leg, level.value().servoRad[leg]).value());
}

}  // namespace

DigitalTwin::DigitalTwin(const config::RigConfig& rig, const TwinParams& params)
    : rig_(rig),
      params_(validated(params)),
      pwm_(params.pwmFrequencyHz, params.pca9685OscillatorHz),
      physics_(rig.ballRadiusM, params.rollingDampingPerS),
      servos_{ServoModel(trueCalibration(rig, params, 0), params, neutralPulseUs(rig, pwm_, 0)),
              ServoModel(trueCalibration(rig, params, 1), params, neutralPulseUs(rig, pwm_, 1)),
              ServoModel(trueCalibration(rig, params, 2), params, neutralPulseUs(rig, pwm_, 2))},
      registerUs_{neutralPulseUs(rig, pwm_, 0), neutralPulseUs(rig, pwm_, 1),
                  neutralPulseUs(rig, pwm_, 2)} {
    poseAngles_ = hornRad();
    pose_ = kinematics::solveFk(rig.geometry, poseAngles_).value();
    motion_.rotation = pose_.rotation();
}

void DigitalTwin::writePulses(const std::array<double, 3>& pulsesUs) {
    for (int leg = 0; leg < 3; ++leg) {
        if (std::isfinite(pulsesUs[leg]))
            registerUs_[leg] = pwm_.quantizedUs(pulsesUs[leg]);
    }
}

void DigitalTwin::setBall(const BallState& ball) {
    ball_ = ball;
    fellAtS_.reset();
}

void DigitalTwin::pushBall(double dvxMps, double dvyMps) {
    ball_.vxMps += dvxMps;
    ball_.vyMps += dvyMps;
}

kinematics::ServoAngles DigitalTwin::hornRad() const {
    return {servos_[0].hornRad(), servos_[1].hornRad(), servos_[2].hornRad()};
}

void DigitalTwin::advanceTo(double timeS) {
    while (timeS - timeS_ > 1e-12) {
        double dt = std::min(params_.physicsStepS, timeS - timeS_);
        // Servos read the registers at the start of each PWM frame: land exactly on it.
        if (nextFrameS_ > timeS_ && nextFrameS_ - timeS_ < dt)
            dt = nextFrameS_ - timeS_;
        stepOnce(dt);
    }
    // Land exactly on the requested time so callers can compare event times with <=.
    timeS_ = std::max(timeS_, timeS);
}

void DigitalTwin::stepOnce(double dtS) {
    if (timeS_ + 1e-12 >= nextFrameS_) {
        for (int leg = 0; leg < 3; ++leg)
            servos_[leg].receivePulse(registerUs_[leg]);
        nextFrameS_ += pwm_.periodS();
    }
    for (auto& servo : servos_)
        servo.advance(dtS);
    updatePlate(dtS);
    if (ballOnPlate()) {
        ball_ = physics_.step(ball_, motion_, dtS);
        if (std::hypot(ball_.xM, ball_.yM) > rig_.geometry.plateRadiusM)
            fellAtS_ = timeS_ + dtS;
    }
    timeS_ += dtS;
}

void DigitalTwin::updatePlate(double dtS) {
    const kinematics::ServoAngles angles = hornRad();
    if (angles == poseAngles_) {
        // A still linkage: no velocity, no acceleration.
        motion_.angularAcceleration = -motion_.angularVelocity / dtS;
        motion_.angularVelocity.setZero();
        motion_.centreAcceleration = -centreVelocity_ / dtS;
        centreVelocity_.setZero();
        return;
    }
    const auto fk = kinematics::solveFk(rig_.geometry, angles, &pose_);
    if (!fk)
        return;  // cannot happen inside the servo range; keep the last pose
    const kinematics::PlatePose next = fk.value();
    const Eigen::Matrix3d rotation = next.rotation();
    const Eigen::AngleAxisd turn(rotation * motion_.rotation.transpose());
    const Eigen::Vector3d omega = turn.axis() * (turn.angle() / dtS);
    const Eigen::Vector3d velocity = (next.centre() - pose_.centre()) / dtS;
    motion_.angularAcceleration = (omega - motion_.angularVelocity) / dtS;
    motion_.angularVelocity = omega;
    motion_.centreAcceleration = (velocity - centreVelocity_) / dtS;
    motion_.rotation = rotation;
    centreVelocity_ = velocity;
    pose_ = next;
    poseAngles_ = angles;
}

}  // namespace ballplate::twin
