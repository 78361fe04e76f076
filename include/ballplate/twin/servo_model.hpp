#pragma once

#include "ballplate/kinematics/servo_map.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::twin {

/// One hobby servo: it reads the pulse once per PWM frame, drives its motor toward that angle
/// at a limited speed, ignores errors inside its dead band, and its horn lags the motor by up to
/// the gear backlash. Angles are shaft degrees internally; the horn angle γ is what it reports.
class ServoModel {
  public:
    /// A servo whose real horn-level angle is `truth.hornLevelDeg`, resting where the pulse
    /// `initialPulseUs` puts it (as after power-up at the neutral pulse).
    ServoModel(const kinematics::ServoCalibration& truth, const TwinParams& params,
               double initialPulseUs);

    /// The pulse received in this PWM frame becomes the new target.
    void receivePulse(double pulseUs);
    /// Runs the motor for `dtS`.
    void advance(double dtS);

    /// The horn angle γ (radians), after backlash.
    double hornRad() const;
    /// The motor's angle as γ (radians), before backlash.
    double motorRad() const;

  private:
    double shaftToServoRad(double shaftDeg) const;

    kinematics::ServoCalibration truth_;
    double speedDegPerS_;
    double responseS_;
    double deadBandDeg_;
    double backlashDeg_;
    double targetShaftDeg_;
    double motorShaftDeg_;
    double hornShaftDeg_;
};

}  // namespace ballplate::twin
