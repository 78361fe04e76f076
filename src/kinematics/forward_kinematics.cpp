#include "ballplate/kinematics/forward_kinematics.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace ballplate::kinematics {
namespace {

constexpr int kMaxIterations = 30;
// Residual of |J3a − J3b|² − side², in m²: 1e-15 m² is about 3e-15 m of joint distance.
constexpr double kResidualM2 = 1e-15;

struct LegFrame {
    Eigen::Vector3d elbow;   // J2 in the base frame
    Eigen::Vector3d inward;  // unit horizontal in the leg plane, pointing along +y of the leg
};

// The rod angle φ in the leg plane that puts J3 at `joint`, measured from the leg's +y.
double rodAngleFor(const LegFrame& leg, const Eigen::Vector3d& joint) {
    const Eigen::Vector3d rod = joint - leg.elbow;
    return std::atan2(rod.z(), rod.dot(leg.inward));
}

Eigen::Vector3d jointAt(const LegFrame& leg, double rodAngle, double rodLengthM) {
    return leg.elbow + rodLengthM * (std::cos(rodAngle) * leg.inward +
                                     std::sin(rodAngle) * Eigen::Vector3d::UnitZ());
}

PlatePose poseFromJoints(const std::array<Eigen::Vector3d, 3>& joints, double plateJointRadiusM) {
    const Eigen::Vector3d centre = (joints[0] + joints[1] + joints[2]) / 3.0;
    const Eigen::Vector3d normal =
        (joints[1] - joints[0]).cross(joints[2] - joints[0]).normalized();
    // Leg 1's joint lies on the plate's +y axis; orthogonalise against the normal for safety.
    Eigen::Vector3d yAxis = (joints[0] - centre) / plateJointRadiusM;
    yAxis = (yAxis - yAxis.dot(normal) * normal).normalized();
    Eigen::Matrix3d rotation;
    rotation.col(0) = yAxis.cross(normal);
    rotation.col(1) = yAxis;
    rotation.col(2) = normal;

    const Tilt tilt = tiltFromNormal(normal);
    const Eigen::Matrix3d spin = (rotY(tilt.betaRad) * rotX(tilt.alphaRad)).transpose() * rotation;
    PlatePose pose;
    pose.alphaRad = tilt.alphaRad;
    pose.betaRad = tilt.betaRad;
    pose.yawRad = std::atan2(spin(1, 0), spin(0, 0));
    pose.xM = centre.x();
    pose.yM = centre.y();
    pose.heightM = centre.z();
    return pose;
}

}  // namespace

Result<PlatePose> solveFk(const RigGeometry& geometry, const ServoAngles& servoRad,
                          const PlatePose* guess) {
    for (double angle : servoRad) {
        if (!std::isfinite(angle))
            return Result<PlatePose>::failure("servo angle is not finite");
    }
    PlatePose start = guess ? *guess : PlatePose{0, 0, 0, 0, 0, geometry.neutralHeightM};

    std::array<LegFrame, 3> legs;
    Eigen::Vector3d rod;
    for (int i = 0; i < kLegCount; ++i) {
        legs[i].elbow = elbowJoint(geometry, i, servoRad[i]);
        legs[i].inward = rotZ(legAngleRad(i)) * Eigen::Vector3d::UnitY();
        const Eigen::Vector3d guessJoint =
            start.centre() + start.rotation() * plateJointOnPlate(geometry, i);
        rod[i] = rodAngleFor(legs[i], guessJoint);
    }

    const double side2 = 3.0 * geometry.plateJointRadiusM * geometry.plateJointRadiusM;
    const double l2 = geometry.rodLengthM;
    constexpr int kPairs[3][2] = {{0, 1}, {1, 2}, {2, 0}};
    std::array<Eigen::Vector3d, 3> joints;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
        std::array<Eigen::Vector3d, 3> tangent;
        for (int i = 0; i < kLegCount; ++i) {
            joints[i] = jointAt(legs[i], rod[i], l2);
            tangent[i] = l2 * (-std::sin(rod[i]) * legs[i].inward +
                               std::cos(rod[i]) * Eigen::Vector3d::UnitZ());
        }
        Eigen::Vector3d residual;
        Eigen::Matrix3d jacobian = Eigen::Matrix3d::Zero();
        for (int p = 0; p < 3; ++p) {
            const int a = kPairs[p][0];
            const int b = kPairs[p][1];
            const Eigen::Vector3d diff = joints[a] - joints[b];
            residual[p] = diff.squaredNorm() - side2;
            jacobian(p, a) = 2.0 * diff.dot(tangent[a]);
            jacobian(p, b) = -2.0 * diff.dot(tangent[b]);
        }
        if (residual.cwiseAbs().maxCoeff() < kResidualM2) {
            return Result<PlatePose>::success(poseFromJoints(joints, geometry.plateJointRadiusM));
        }
        const Eigen::Vector3d step = jacobian.partialPivLu().solve(residual);
        if (!step.allFinite())
            break;
        rod -= step;
    }
    return Result<PlatePose>::failure("servo angles do not assemble into a plate pose");
}

}  // namespace ballplate::kinematics
