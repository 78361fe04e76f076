#pragma once

#include <array>

#include "ballplate/actuation/pca9685_timing.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::actuation {

/// What one command sends to the PCA9685, and the tilt those ticks really give.
struct PulsePlan {
    std::array<int, 3> ticks{};
    std::array<double, 3> pulsesUs{};  ///< ticks × tick length
    kinematics::Tilt expectedTilt;     ///< forward kinematics of the rounded pulses
};

/// Turns IK servo angles into PCA9685 ticks, as precisely as the hardware allows:
/// - gear play: when a servo reverses, its motor must first cross the play before the horn
///   moves, so the planner leads the motor by half the play in the direction of travel;
/// - ticks: rounding each servo on its own leaves the plate up to about 0.2° off; the plate has
///   a spare degree of freedom (height), so the planner tries the eight floor/ceiling
///   combinations and keeps the one whose real tilt is closest to the command.
class PulsePlanner {
  public:
    /// A planner for the rig's servo map, backlash and PCA9685 frequency and oscillator, with
    /// every horn centred in its play (as after power-up).
    explicit PulsePlanner(const config::RigConfig& rig);

    /// The best tick combination for `solution`; fails if no combination stays in the pulse
    /// range. Remembers which way each servo last moved.
    Result<PulsePlan> plan(const kinematics::IkSolution& solution);
    /// Forgets the direction of travel (horns assumed centred in their play).
    void reset() { side_ = {0, 0, 0}; }
    const Pca9685Timing& timing() const { return timing_; }

  private:
    kinematics::RigGeometry geometry_;
    kinematics::ServoMap servos_;
    Pca9685Timing timing_;
    std::array<int, 3> side_{};  // +1: horn rests on the lower flank of the play (moving up)
    kinematics::ServoAngles lastWantedRad_{};
    bool haveLast_ = false;
};

}  // namespace ballplate::actuation
