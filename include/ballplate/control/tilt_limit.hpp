#pragma once

#include <cmath>

#include "ballplate/kinematics/plate_pose.hpp"

namespace ballplate::control {

/// `tilt` scaled down along its own direction so its magnitude is at most `limitRad`.
inline kinematics::Tilt limitMagnitude(const kinematics::Tilt& tilt, double limitRad) {
    const double magnitude = std::hypot(tilt.alphaRad, tilt.betaRad);
    if (!(magnitude > limitRad))
        return tilt;
    return {tilt.alphaRad * limitRad / magnitude, tilt.betaRad * limitRad / magnitude};
}

}  // namespace ballplate::control
