#include "ballplate/twin/ball_physics.hpp"

#include <Eigen/Geometry>

#include "ballplate/common/rolling_ball.hpp"

namespace ballplate::twin {
BallPhysics::BallPhysics(double ballRadiusM, double dampingPerS, double rollingFraction)
    : ballRadiusM_(ballRadiusM), dampingPerS_(dampingPerS), rollingFraction_(rollingFraction) {}

Eigen::Vector2d BallPhysics::acceleration(const BallState& s, const PlateMotion& plate) const {
    const Eigen::Matrix3d toPlate = plate.rotation.transpose();
    const Eigen::Vector3d omega = toPlate * plate.angularVelocity;
    const Eigen::Vector3d omegaDot = toPlate * plate.angularAcceleration;
    const Eigen::Vector3d centre(s.xM, s.yM, ballRadiusM_);
    const Eigen::Vector3d velocity(s.vxMps, s.vyMps, 0.0);
    const Eigen::Vector3d gravity(0.0, 0.0, -kGravityMps2);

    const Eigen::Vector3d specific = toPlate * (gravity - plate.centreAcceleration) -
                                     omegaDot.cross(centre) - omega.cross(omega.cross(centre)) -
                                     2.0 * omega.cross(velocity);
    return rollingFraction_ * specific.head<2>() - dampingPerS_ * velocity.head<2>();
}

BallState BallPhysics::step(const BallState& s, const PlateMotion& plate, double dtS) const {
    auto derivative = [&](const BallState& x) {
        const Eigen::Vector2d a = acceleration(x, plate);
        return Eigen::Vector4d(x.vxMps, x.vyMps, a.x(), a.y());
    };
    auto offset = [](const BallState& x, const Eigen::Vector4d& d, double h) {
        return BallState{x.xM + h * d[0], x.yM + h * d[1], x.vxMps + h * d[2], x.vyMps + h * d[3]};
    };
    const Eigen::Vector4d k1 = derivative(s);
    const Eigen::Vector4d k2 = derivative(offset(s, k1, 0.5 * dtS));
    const Eigen::Vector4d k3 = derivative(offset(s, k2, 0.5 * dtS));
    const Eigen::Vector4d k4 = derivative(offset(s, k3, dtS));
    return offset(s, (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0, dtS);
}

}  // namespace ballplate::twin
