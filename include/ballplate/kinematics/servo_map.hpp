#pragma once

#include <array>

#include "ballplate/common/result.hpp"
#include "ballplate/kinematics/geometry.hpp"

namespace ballplate::kinematics {

/// How one servo turns a pulse into a horn angle (from the rig configuration).
/// shaft angle = hornLevelDeg + direction·γ; pulse = pulseAtZeroDegUs + shaft·usPerDeg.
struct ServoCalibration {
    int channel = 0;                ///< PCA9685 output channel
    double hornLevelDeg = 0.0;      ///< shaft angle with the horn horizontal (the old "trim")
    int direction = 1;              ///< +1 if a larger shaft angle raises J2, −1 if it lowers it
    double pulseAtZeroDegUs = 0.0;  ///< pulse for shaft angle 0°
    double usPerDeg = 0.0;          ///< pulse change per degree of shaft rotation
    double pulseMinUs = 0.0;        ///< smallest pulse ever sent to this servo
    double pulseMaxUs = 0.0;        ///< largest pulse ever sent to this servo
    double backlashDeg = 0.0;       ///< gear play at the horn as measured on the bench
    double deadBandUs = 0.0;        ///< pulse change the servo ignores (it stops this far short)
};

/// Servo angles ↔ pulses for the three servos, in one place, with the pulse range enforced.
class ServoMap {
  public:
    /// Builds the map; the calibrations are assumed validated by the config loader.
    explicit ServoMap(const std::array<ServoCalibration, 3>& servos);

    /// The pulse for servo `leg` at angle γ, or an error if it falls outside the pulse range.
    Result<double> pulseUsFor(int leg, double servoRad) const;
    /// Pulses for all three servos; fails (naming the servo) if any is out of range or not finite.
    Result<std::array<double, 3>> pulsesUsFor(const ServoAngles& servoRad) const;
    /// The horn angle γ a pulse produces.
    double servoRadFor(int leg, double pulseUs) const;
    /// The smallest and largest γ the pulse range allows for servo `leg`.
    std::array<double, 2> servoRangeRad(int leg) const;
    /// The calibration of servo `leg`.
    const ServoCalibration& calibration(int leg) const { return servos_[leg]; }

  private:
    std::array<ServoCalibration, 3> servos_;
};

}  // namespace ballplate::kinematics
