#pragma once

#include "ballplate/common/result.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "ballplate/kinematics/servo_map.hpp"

namespace ballplate::kinematics {

/// The set of tilts the rig can really take: at most the tilt limit from level (in any direction),
/// solvable by the exact IK, and with every servo inside its pulse range. Every path to the
/// servos (live loop, twin runs, tuning, commissioning, jogging) goes through it.
class ReachableTilt {
  public:
    /// The set at plate height `heightM`.
    ReachableTilt(const RigGeometry& geometry, const ServoMap& servos, double tiltLimitRad,
                  double heightM);

    /// The IK solution for `tilt`, or why it is not reachable.
    Result<IkSolution> solve(const Tilt& tilt) const;
    /// True when `tilt` is in the set.
    bool reachable(const Tilt& tilt) const { return solve(tilt).ok(); }
    /// The largest reachable tilt magnitude along direction atan2(β, α), to within 1e-6 rad.
    double maxTiltRad(double directionRad) const;
    /// `tilt` if reachable, otherwise the reachable tilt on the same ray nearest to it.
    Tilt clamp(const Tilt& tilt) const;

    double tiltLimitRad() const { return tiltLimitRad_; }
    double heightM() const { return heightM_; }
    const RigGeometry& geometry() const { return geometry_; }
    const ServoMap& servos() const { return servos_; }

  private:
    RigGeometry geometry_;
    ServoMap servos_;
    double tiltLimitRad_;
    double heightM_;
};

}  // namespace ballplate::kinematics
