#pragma once

#include <Eigen/Core>

namespace ballplate::kinematics {

/// A commanded plate tilt in the thesis convention: R = Ry(β)·Rx(α).
struct Tilt {
    double alphaRad = 0.0;  ///< about x
    double betaRad = 0.0;   ///< about y

    bool operator==(const Tilt&) const = default;
};

/// The plate's full pose: tilt, centre position and the parasitic spin about its normal.
/// Orientation R = Ry(β)·Rx(α)·Rz(yaw), so the yaw never changes the normal.
struct PlatePose {
    double alphaRad = 0.0;
    double betaRad = 0.0;
    double yawRad = 0.0;
    double xM = 0.0;
    double yM = 0.0;
    double heightM = 0.0;

    /// The plate orientation matrix.
    Eigen::Matrix3d rotation() const;
    /// The plate centre in the base frame.
    Eigen::Vector3d centre() const { return {xM, yM, heightM}; }
    /// The unit normal of the plate in the base frame.
    Eigen::Vector3d normal() const;
};

/// The unit plate normal for tilt (α, β): (sin β·cos α, −sin α, cos β·cos α).
Eigen::Vector3d tiltNormal(const Tilt& tilt);

/// The tilt (α, β) whose normal is `normal` (need not be unit length).
Tilt tiltFromNormal(const Eigen::Vector3d& normal);

/// How far `tilt` turns the plate from level: the angle between its normal and vertical. This is
/// the tilt's magnitude every limit is on.
double tiltFromLevelRad(const Tilt& tilt);

/// `tilt` scaled down along its own direction until it is at most `limitRad` from level.
Tilt limitTiltFromLevel(const Tilt& tilt, double limitRad);

/// The angle between two directions, in radians.
double angleBetweenRad(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace ballplate::kinematics
