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
/// - it keeps a model of each servo (where it believes the motor and the horn are): a servo
///   ignores pulse changes inside its dead band and stops half a dead band short of a target,
///   and the horn only moves when the motor pushes it at an edge of the gear play. So the
///   planner asks for the motor position that pushes the horn to where it is wanted;
/// - ticks: rounding each servo on its own leaves the plate up to about 0.2° off; the plate has
///   a spare degree of freedom (height), so the planner tries the eight floor/ceiling
///   combinations and keeps the one whose predicted horns give the tilt closest to the command.
class PulsePlanner {
  public:
    /// A planner for the rig's servo map, play, dead band and PCA9685 timing. Until the first
    /// plan it knows nothing of the servos; the first command is taken as where they rest.
    explicit PulsePlanner(const config::RigConfig& rig);

    /// The best tick combination for `solution`; fails if no combination stays in the pulse
    /// range. Updates the servo model with what the chosen ticks will do.
    Result<PulsePlan> plan(const kinematics::IkSolution& solution);
    /// The operator's per-servo trims (µs), added to each pulse before it is rounded to ticks
    /// and checked against the pulse range. A trim corrects a horn that sits off its nominal
    /// angle, so the servo model takes the trimmed pulse as putting the horn where the
    /// untrimmed one should.
    void setTrimsUs(const std::array<double, 3>& trimUs) { trimUs_ = trimUs; }
    /// Forgets the servo model (e.g. after a firmware reset moved the servos to neutral).
    void reset() { known_ = false; }
    const Pca9685Timing& timing() const { return timing_; }

  private:
    struct ServoBelief {
        double motorRad = 0.0;
        double hornRad = 0.0;
    };
    // Where servo `leg` ends up if sent `pulseUs` from `belief`.
    ServoBelief predict(int leg, const ServoBelief& belief, double pulseUs) const;

    kinematics::RigGeometry geometry_;
    kinematics::ServoMap servos_;
    Pca9685Timing timing_;
    std::array<ServoBelief, 3> belief_{};
    std::array<double, 3> trimUs_{};
    bool known_ = false;
};

}  // namespace ballplate::actuation
