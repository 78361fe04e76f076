#pragma once

#include "ballplate/common/result.hpp"
#include "ballplate/kinematics/geometry.hpp"
#include "ballplate/kinematics/plate_pose.hpp"

namespace ballplate::kinematics {

/// Forward kinematics: the plate pose the three servo angles produce.
/// Newton's method on the three rod angles, started from `guess` (the neutral pose if null) so
/// repeated calls follow the same assembly branch.
Result<PlatePose> solveFk(const RigGeometry& geometry, const ServoAngles& servoRad,
                          const PlatePose* guess = nullptr);

}  // namespace ballplate::kinematics
