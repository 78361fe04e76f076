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

double tiltFromLevelRad(const Tilt& tilt) {
    return std::acos(std::clamp(std::cos(tilt.alphaRad) * std::cos(tilt.betaRad), -1.0, 1.0));
}

Tilt limitTiltFromLevel(const Tilt& tilt, double limitRad) {
    if (!(tiltFromLevelRad(tilt) > limitRad))
        return tilt;
    // The angle from level grows with the scale along a ray (under 90°), so bisection finds the
    // largest scale inside; the lower end is kept, so the result never lies past the limit.
    double inside = 0.0;
    double outside = 1.0;
    for (int i = 0; i < 60; ++i) {
        const double middle = 0.5 * (inside + outside);
        (tiltFromLevelRad({middle * tilt.alphaRad, middle * tilt.betaRad}) <= limitRad ? inside
                                                                                       : outside) =
            middle;
    }
    return {inside * tilt.alphaRad, inside * tilt.betaRad};
}

double angleBetweenRad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    // atan2 of cross and dot stays accurate for the tiny angles the round-trip tests check.
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace ballplate::kinematics
