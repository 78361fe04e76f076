#include "ballplate/kinematics/geometry.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "ballplate/common/units.hpp"

namespace ballplate::kinematics {

double legAngleRad(int leg) {
    return degToRad(120.0 * leg);
}

Eigen::Matrix3d rotZ(double angleRad) {
    return Eigen::AngleAxisd(angleRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Matrix3d rotY(double angleRad) {
    return Eigen::AngleAxisd(angleRad, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

Eigen::Matrix3d rotX(double angleRad) {
    return Eigen::AngleAxisd(angleRad, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

Eigen::Vector3d baseJoint(const RigGeometry& geometry, int leg) {
    return rotZ(legAngleRad(leg)) * Eigen::Vector3d(0.0, geometry.baseJointRadiusM, 0.0);
}

Eigen::Vector3d elbowJoint(const RigGeometry& geometry, int leg, double servoRad) {
    const Eigen::Vector3d inLegFrame(
        0.0, geometry.baseJointRadiusM - geometry.hornLengthM * std::cos(servoRad),
        geometry.hornLengthM * std::sin(servoRad));
    return rotZ(legAngleRad(leg)) * inLegFrame;
}

Eigen::Vector3d plateJointOnPlate(const RigGeometry& geometry, int leg) {
    return rotZ(legAngleRad(leg)) * Eigen::Vector3d(0.0, geometry.plateJointRadiusM, 0.0);
}

}  // namespace ballplate::kinematics
