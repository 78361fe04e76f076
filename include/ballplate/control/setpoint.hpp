#pragma once

#include <optional>

#include "ballplate/kinematics/plate_pose.hpp"

namespace ballplate::control {

/// Where the ball should be, in plate metres, with the path's own velocity and acceleration
/// (zero for a fixed point) so a moving setpoint can be tracked without lag.
struct Setpoint {
    double xM = 0.0;
    double yM = 0.0;
    double vxMps = 0.0;
    double vyMps = 0.0;
    double axMps2 = 0.0;
    double ayMps2 = 0.0;

    bool operator==(const Setpoint&) const = default;
};

/// One ball observation on the plate, stamped with the time the image was exposed.
struct BallMeasurement {
    bool seen = false;
    double xM = 0.0;
    double yM = 0.0;
    double timeS = 0.0;
    /// The plate's tilt against a true level in the same image, when the camera has a level
    /// reference and a fresh pose of the board (none otherwise).
    std::optional<kinematics::Tilt> plateTilt;
};

}  // namespace ballplate::control
