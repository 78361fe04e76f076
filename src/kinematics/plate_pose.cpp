#include "ballplate/kinematics/plate_pose.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ballplate/kinematics/geometry.hpp"

namespace ballplate::kinematics {

Eigen::Matrix3d PlatePose::rotation() const {
    return rotY(betaRad) * rotX(alphaRad) * rotZ(yawRad);
}

Eigen::Vector3d PlatePose::normal() const {
    return tiltNormal({alphaRad, betaRad});
}

Eigen::Vector3d tiltNormal(const Tilt& tilt) {
    return {std::sin(tilt.betaRad) * std::cos(tilt.alphaRad), -std::sin(tilt.alphaRad),
            std::cos(tilt.betaRad) * std::cos(tilt.alphaRad)};
}

Tilt tiltFromNormal(const Eigen::Vector3d& normal) {
    const Eigen::Vector3d n = normal.normalized();
    return {std::asin(std::clamp(-n.y(), -1.0, 1.0)), std::atan2(n.x(), n.z())};
}

double angleBetweenRad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    // atan2 of cross and dot stays accurate for the tiny angles the round-trip tests check.
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace ballplate::kinematics
