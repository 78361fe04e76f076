#include "ballplate/twin/servo_model.hpp"

#include <algorithm>
#include <cmath>

#include "ballplate/common/units.hpp"

namespace ballplate::twin {

ServoModel::ServoModel(const kinematics::ServoCalibration& truth, const TwinParams& params,
                       double initialPulseUs)
    : truth_(truth),
      speedDegPerS_(params.servoSpeedDegPerS),
      responseS_(params.servoResponseS),
      deadBandDeg_(params.servoDeadBandUs / truth.usPerDeg),
      backlashDeg_(params.servoBacklashDeg) {
    receivePulse(initialPulseUs);
    motorShaftDeg_ = hornShaftDeg_ = targetShaftDeg_;
}

void ServoModel::receivePulse(double pulseUs) {
    targetShaftDeg_ = (pulseUs - truth_.pulseAtZeroDegUs) / truth_.usPerDeg;
}

void ServoModel::advance(double dtS) {
    const double error = targetShaftDeg_ - motorShaftDeg_;
    // Inside half the dead band the servo's amplifier does not drive the motor at all.
    if (std::abs(error) > 0.5 * deadBandDeg_) {
        const double speed = std::min(speedDegPerS_, std::abs(error) / responseS_);
        const double move = std::min(std::abs(error), speed * dtS);
        motorShaftDeg_ += std::copysign(move, error);
    }
    const double halfPlay = 0.5 * backlashDeg_;
    hornShaftDeg_ = std::clamp(hornShaftDeg_, motorShaftDeg_ - halfPlay, motorShaftDeg_ + halfPlay);
}

double ServoModel::shaftToServoRad(double shaftDeg) const {
    return degToRad((shaftDeg - truth_.hornLevelDeg) / truth_.direction);
}

double ServoModel::hornRad() const {
    return shaftToServoRad(hornShaftDeg_);
}
double ServoModel::motorRad() const {
    return shaftToServoRad(motorShaftDeg_);
}

}  // namespace ballplate::twin
