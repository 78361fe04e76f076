#pragma once

#include <Eigen/Core>

#include "ballplate/common/rolling_ball.hpp"

namespace ballplate::twin {

/// The ball's contact point and velocity in the plate's own frame (metres, m/s).
struct BallState {
    double xM = 0.0;
    double yM = 0.0;
    double vxMps = 0.0;
    double vyMps = 0.0;
};

/// How the plate moves during one physics step, all in the base (world) frame.
struct PlateMotion {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d angularVelocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d angularAcceleration = Eigen::Vector3d::Zero();
    Eigen::Vector3d centreAcceleration = Eigen::Vector3d::Zero();
};

/// A hollow ball (I = 2/3·m·r²) rolling without slip on the moving plate. The thesis's nonlinear
/// plant generalised to the plate's full motion: gravity and the frame's inertial terms
/// (translation, Euler, centrifugal, Coriolis) in the plate frame, scaled by m/(m + I/r²) (3/5
/// for the thesis's hollow ball).
class BallPhysics {
  public:
    /// A ball of radius `ballRadiusM` with viscous rolling loss `dampingPerS` (0 in the thesis's
    /// plant) and rolling fraction m/(m + I/r²).
    BallPhysics(double ballRadiusM, double dampingPerS,
                double rollingFraction = kHollowBallRollingFraction);

    /// The ball's acceleration along the plate (x, y) for `state` on a plate moving as `plate`.
    Eigen::Vector2d acceleration(const BallState& state, const PlateMotion& plate) const;
    /// One classic RK4 step of `dtS` with the plate motion held over the step.
    BallState step(const BallState& state, const PlateMotion& plate, double dtS) const;

  private:
    double ballRadiusM_;
    double dampingPerS_;
    double rollingFraction_;
};

}  // namespace ballplate::twin
