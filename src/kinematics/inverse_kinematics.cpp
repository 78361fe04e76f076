#include "ballplate/kinematics/inverse_kinematics.hpp"

#include <cmath>
#include <sstream>

#include "ballplate/common/units.hpp"

namespace ballplate::kinematics {
namespace {

std::string describeLeg(int leg) {
    return "leg " + std::to_string(leg + 1);
}

bool isFinite(const Tilt& tilt, double heightM) {
    return std::isfinite(tilt.alphaRad) && std::isfinite(tilt.betaRad) && std::isfinite(heightM);
}

}  // namespace

Result<double> solveLegAngle(const RigGeometry& geometry, int leg, double yLegM, double zLegM) {
    const double l1 = geometry.hornLengthM;
    const double l2 = geometry.rodLengthM;
    // With J2 = (d_b − l1·cos γ, l1·sin γ), |J2 − J3| = l2 reduces to D·cos γ + Z·sin γ = K.
    const double d = geometry.baseJointRadiusM - yLegM;
    const double z = zLegM;
    const double rho = std::hypot(d, z);
    const double k = (d * d + z * z + l1 * l1 - l2 * l2) / (2.0 * l1);
    if (rho <= 0.0 || std::abs(k) > rho) {
        std::ostringstream reason;
        reason << describeLeg(leg) << ": ball joint is " << mToCm(rho) << " cm from the servo axis,"
               << " outside the legs' reach of " << mToCm(std::abs(l2 - l1)) << " to "
               << mToCm(l1 + l2) << " cm";
        return Result<double>::failure(reason.str());
    }
    // The smaller root is the inward elbow (J2 between the servo axis and the base centre).
    return Result<double>::success(std::atan2(z, d) - std::acos(k / rho));
}

Result<IkSolution> solveExactIk(const RigGeometry& geometry, const Tilt& tilt, double heightM) {
    if (!isFinite(tilt, heightM))
        return Result<IkSolution>::failure("tilt or height is not finite");
    const Eigen::Matrix3d tiltOnly = rotY(tilt.betaRad) * rotX(tilt.alphaRad);
    // Summing the three leg-plane constraints leaves one equation in the spin alone.
    const double yaw = std::atan2(tiltOnly(0, 1) - tiltOnly(1, 0), tiltOnly(0, 0) + tiltOnly(1, 1));
    const Eigen::Matrix3d rotation = tiltOnly * rotZ(yaw);

    // Each leg then gives u_i·c = −u_i·(R p_i); the three are consistent, solve by least squares.
    Eigen::Vector2d centreXY = Eigen::Vector2d::Zero();
    for (int leg = 0; leg < kLegCount; ++leg) {
        const double angle = legAngleRad(leg);
        const Eigen::Vector3d u(std::cos(angle), std::sin(angle), 0.0);
        const double offset = u.dot(rotation * plateJointOnPlate(geometry, leg));
        centreXY -= (2.0 / 3.0) * offset * u.head<2>();
    }

    IkSolution solution;
    solution.pose = {tilt.alphaRad, tilt.betaRad, yaw, centreXY.x(), centreXY.y(), heightM};
    const Eigen::Vector3d centre = solution.pose.centre();
    for (int leg = 0; leg < kLegCount; ++leg) {
        const Eigen::Vector3d joint = centre + rotation * plateJointOnPlate(geometry, leg);
        const Eigen::Vector3d inLeg = rotZ(-legAngleRad(leg)) * joint;
        const Result<double> angle = solveLegAngle(geometry, leg, inLeg.y(), inLeg.z());
        if (!angle)
            return Result<IkSolution>::failure(angle.error());
        solution.servoRad[leg] = angle.value();
    }
    return Result<IkSolution>::success(solution);
}

Result<IkSolution> solveThesisIk(const RigGeometry& geometry, const Tilt& tilt, double heightM) {
    if (!isFinite(tilt, heightM))
        return Result<IkSolution>::failure("tilt or height is not finite");
    const Eigen::Matrix3d rotation = rotY(tilt.betaRad) * rotX(tilt.alphaRad);
    const Eigen::Vector3d centre(0.0, 0.0, heightM);
    const Eigen::Vector3d keepCentre = centre - rotation * centre;  // thesis eq. 4.11
    const double l1 = geometry.hornLengthM;
    const double l2 = geometry.rodLengthM;
    const double y1 = geometry.baseJointRadiusM;
    const double z1 = 0.0;

    IkSolution solution;
    solution.pose = {tilt.alphaRad, tilt.betaRad, 0.0, 0.0, 0.0, heightM};
    for (int leg = 0; leg < kLegCount; ++leg) {
        const Eigen::Vector3d jointLevel =
            rotZ(legAngleRad(leg)) * Eigen::Vector3d(0.0, geometry.plateJointRadiusM, heightM);
        const Eigen::Vector3d joint = rotation * jointLevel + keepCentre;
        const Eigen::Vector3d inLeg = rotZ(-legAngleRad(leg)) * joint;  // x is then dropped
        const double y3 = inLeg.y();
        const double z3 = inLeg.z();
        // Thesis eqs. 4.17–4.21: the line through both circle intersections, then a quadratic.
        const double cz = (y1 - y3) / (z1 - z3);
        const double dz =
            ((l1 * l1 - l2 * l2) - (y1 * y1 - y3 * y3) - (z1 * z1 - z3 * z3)) / (2.0 * (z1 - z3));
        const double a = 1.0 + cz * cz;
        const double b = -2.0 * y1 + 2.0 * cz * dz + 2.0 * z1 * cz;
        const double c = y1 * y1 + dz * dz + 2.0 * z1 * dz + z1 * z1 - l1 * l1;
        const double discriminant = b * b - 4.0 * a * c;
        if (!(discriminant >= 0.0)) {
            return Result<IkSolution>::failure(describeLeg(leg) +
                                               ": negative discriminant, pose out of reach");
        }
        double best = 0.0;
        bool found = false;
        for (double sign : {-1.0, 1.0}) {
            const double y2 = (-b + sign * std::sqrt(discriminant)) / (2.0 * a);
            const double z2 = -cz * y2 - dz;
            const double gamma = std::asin(std::clamp((z2 - z1) / l1, -1.0, 1.0));
            if (!found || std::abs(gamma) < std::abs(best))
                best = gamma;
            found = true;
        }
        solution.servoRad[leg] = best;
    }
    return Result<IkSolution>::success(solution);
}

}  // namespace ballplate::kinematics
