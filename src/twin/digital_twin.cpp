#include "ballplate/twin/digital_twin.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::twin {
namespace {

const TwinParams& validated(const TwinParams& params) {
    if (auto problem = params.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    return params;
}

}  // namespace

kinematics::ServoCalibration trueServoCalibration(const config::RigConfig& rig,
                                                  const TwinParams& params, int leg) {
    kinematics::ServoCalibration truth = rig.servos[leg];
    if (params.servoReversed[leg]) {
        // Mounted the other way round with its horn set level at the same pulse: the level
        // pose is as the file says, every move from it goes the wrong way.
        truth.hornLevelDeg += 2.0 * truth.direction * radToDeg(rig.levelServoRad()[leg]);
        truth.direction = -truth.direction;
    }
    truth.hornLevelDeg += params.servoTrimErrorDeg[leg];
    truth.usPerDeg *= params.servoPulseScale[leg];
    truth.pulseAtZeroDegUs += params.servoPulseOffsetUs[leg];
    return truth;
}

namespace {

// Which servo's pulse reaches each real servo: the one the driver sends to the channel the
// servo is really plugged into (−1: none, it never gets a pulse).
std::array<int, 3> pulseSources(const std::array<int, 3>& driverChannels,
                                const TwinParams& params) {
    const std::array<int, 3> plugged = params.servoChannels == std::array<int, 3>{-1, -1, -1}
                                           ? driverChannels
                                           : params.servoChannels;
    std::array<int, 3> sources{-1, -1, -1};
    for (int leg = 0; leg < 3; ++leg) {
        for (int slot = 0; slot < 3; ++slot) {
            if (driverChannels[slot] == plugged[leg])
                sources[leg] = slot;
        }
    }
    return sources;
}

// The neutral pulse as the PCA9685 really outputs it after rounding to its ticks.
double neutralPulseUs(const config::RigConfig& rig, const actuation::Pca9685Timing& pwm, int leg) {
    return pwm.quantizedUs(rig.servoMap().pulseUsFor(leg, rig.levelServoRad()[leg]).value());
}

}  // namespace

DigitalTwin::DigitalTwin(const config::RigConfig& rig, const TwinParams& params)
    : rig_(rig),
      params_(validated(params)),
      pwm_(params.pwmFrequencyHz, params.pca9685OscillatorHz),
      physics_(rig.ballRadiusM, params.rollingDampingPerS, params.ballRollingFraction),
      servos_{
          ServoModel(trueServoCalibration(rig, params, 0), params, neutralPulseUs(rig, pwm_, 0)),
          ServoModel(trueServoCalibration(rig, params, 1), params, neutralPulseUs(rig, pwm_, 1)),
          ServoModel(trueServoCalibration(rig, params, 2), params, neutralPulseUs(rig, pwm_, 2))},
      registerUs_{neutralPulseUs(rig, pwm_, 0), neutralPulseUs(rig, pwm_, 1),
                  neutralPulseUs(rig, pwm_, 2)},
      pulseSource_(pulseSources(rig.channels(), params)) {
    for (int leg = 0; leg < 3; ++leg) {
        if (pulseSource_[leg] >= 0 && pulseSource_[leg] != leg)
            servos_[leg] = ServoModel(trueServoCalibration(rig, params, leg), params,
                                      registerUs_[pulseSource_[leg]]);
    }
    poseAngles_ = hornRad();
    pose_ = kinematics::solveFk(rig.geometry, poseAngles_).value();
    motion_.rotation = pose_.rotation();
}

void DigitalTwin::setDriverChannels(const std::array<int, 3>& channelOfServo) {
    pulseSource_ = pulseSources(channelOfServo, params_);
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
        for (int leg = 0; leg < 3; ++leg) {
            if (pulseSource_[leg] >= 0)
                servos_[leg].receivePulse(registerUs_[pulseSource_[leg]]);
        }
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
