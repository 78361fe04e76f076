#include "ballplate/kinematics/servo_map.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ballplate/common/units.hpp"

namespace ballplate::kinematics {

ServoMap::ServoMap(const std::array<ServoCalibration, 3>& servos) : servos_(servos) {}

Result<double> ServoMap::pulseUsFor(int leg, double servoRad) const {
    const ServoCalibration& servo = servos_[leg];
    if (!std::isfinite(servoRad)) {
        return Result<double>::failure("servo " + std::to_string(leg + 1) + ": angle not finite");
    }
    const double shaftDeg = servo.hornLevelDeg + servo.direction * radToDeg(servoRad);
    const double pulse = servo.pulseAtZeroDegUs + shaftDeg * servo.usPerDeg;
    if (pulse < servo.pulseMinUs || pulse > servo.pulseMaxUs) {
        std::ostringstream reason;
        reason << "servo " << leg + 1 << ": " << radToDeg(servoRad) << " deg needs " << pulse
               << " us, outside " << servo.pulseMinUs << ".." << servo.pulseMaxUs << " us";
        return Result<double>::failure(reason.str());
    }
    return Result<double>::success(pulse);
}

Result<std::array<double, 3>> ServoMap::pulsesUsFor(const ServoAngles& servoRad) const {
    std::array<double, 3> pulses{};
    for (int leg = 0; leg < kLegCount; ++leg) {
        const Result<double> pulse = pulseUsFor(leg, servoRad[leg]);
        if (!pulse)
            return Result<std::array<double, 3>>::failure(pulse.error());
        pulses[leg] = pulse.value();
    }
    return Result<std::array<double, 3>>::success(pulses);
}

double ServoMap::servoRadFor(int leg, double pulseUs) const {
    const ServoCalibration& servo = servos_[leg];
    const double shaftDeg = (pulseUs - servo.pulseAtZeroDegUs) / servo.usPerDeg;
    return degToRad((shaftDeg - servo.hornLevelDeg) / servo.direction);
}

std::array<double, 2> ServoMap::servoRangeRad(int leg) const {
    const double a = servoRadFor(leg, servos_[leg].pulseMinUs);
    const double b = servoRadFor(leg, servos_[leg].pulseMaxUs);
    return {std::min(a, b), std::max(a, b)};
}

}  // namespace ballplate::kinematics
