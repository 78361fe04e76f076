#pragma once

#include "ballplate/common/result.hpp"
#include "ballplate/kinematics/geometry.hpp"
#include "ballplate/kinematics/plate_pose.hpp"

namespace ballplate::kinematics {

/// Servo angles for a pose, and the full pose the rig takes with them.
struct IkSolution {
    ServoAngles servoRad{};
    PlatePose pose;  ///< includes the parasitic x, y and yaw the 3RRS forces
};

/// Exact 3RRS inverse kinematics: every ball joint lies in its leg's vertical plane.
/// The parasitic centre shift and spin are solved in closed form; inward elbow.
Result<IkSolution> solveExactIk(const RigGeometry& geometry, const Tilt& tilt, double heightM);

/// The thesis's planar method (kept as the reference): the plate turns about a fixed centre and
/// each leg drops its ball joint's out-of-plane component. Its `pose` is the commanded one.
Result<IkSolution> solveThesisIk(const RigGeometry& geometry, const Tilt& tilt, double heightM);

/// The inward-elbow servo angle that puts J3 at (0, y, z) in leg coordinates, if reachable.
Result<double> solveLegAngle(const RigGeometry& geometry, int leg, double yLegM, double zLegM);

}  // namespace ballplate::kinematics
