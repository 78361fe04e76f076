#pragma once

#include <Eigen/Core>
#include <array>

namespace ballplate::kinematics {

/// The 3RRS rig's dimensions (calib/README.md), in metres.
struct RigGeometry {
    double baseJointRadiusM = 0.0;   ///< d_b: servo axis (J1) distance from the base centre
    double plateJointRadiusM = 0.0;  ///< d_s: ball joint (J3) distance from the plate centre
    double hornLengthM = 0.0;        ///< l1: J1 to J2
    double rodLengthM = 0.0;         ///< l2: J2 to J3
    double neutralHeightM = 0.0;     ///< h: plate centre above the servo axes when level
    double plateRadiusM = 0.0;       ///< the plate disc's radius (ball falls off past it)
};

/// Servo angles γ1..γ3 in radians: 0 with the horn horizontal, positive raising J2.
using ServoAngles = std::array<double, 3>;

/// Number of legs; leg i sits at 120°·i about z from servo 1 on +y.
inline constexpr int kLegCount = 3;

/// The angle of leg i about the base z axis.
double legAngleRad(int leg);

/// Rotation about z by `angleRad`.
Eigen::Matrix3d rotZ(double angleRad);
/// Rotation about y by `angleRad`.
Eigen::Matrix3d rotY(double angleRad);
/// Rotation about x by `angleRad`.
Eigen::Matrix3d rotX(double angleRad);

/// The servo axis point J1 of leg i in the base frame.
Eigen::Vector3d baseJoint(const RigGeometry& geometry, int leg);
/// The elbow J2 of leg i for servo angle γ (inward elbow), in the base frame.
Eigen::Vector3d elbowJoint(const RigGeometry& geometry, int leg, double servoRad);
/// The ball joint J3 of leg i in the plate's own frame (plate centre at the origin).
Eigen::Vector3d plateJointOnPlate(const RigGeometry& geometry, int leg);

}  // namespace ballplate::kinematics
