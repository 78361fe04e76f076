#pragma once

#include <string>
#include <vector>

#include "ballplate/control/setpoint.hpp"

namespace ballplate::control {

/// The shapes the setpoint can follow.
enum class TrajectoryKind { Hold, Circle, FigureEight, Square };

/// A closed path for the ball: shape, centre, size and the time for one lap.
struct TrajectorySpec {
    TrajectoryKind kind = TrajectoryKind::Hold;
    double centreXM = 0.0;
    double centreYM = 0.0;
    double radiusM = 0.05;  ///< circle radius, figure-eight half-width, square half-side
    double periodS = 8.0;

    bool operator==(const TrajectorySpec&) const = default;

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;
};

/// The setpoint `tS` seconds into the path, with the path's velocity and acceleration.
Setpoint trajectorySetpoint(const TrajectorySpec& spec, double tS);

/// A point of a drawn path on the plate.
struct PathPoint {
    double xM = 0.0;
    double yM = 0.0;

    bool operator==(const PathPoint&) const = default;
};

/// `points` points of one lap of `spec`, evenly spaced in time (to draw it or check it fits).
std::vector<PathPoint> trajectoryOutline(const TrajectorySpec& spec, int points = 96);

/// How hard the ball may be turned at a corner of a square or a drawn path (corners become
/// arcs of radius v² / this).
inline constexpr double kCornerAccelerationMps2 = 0.2;

/// The setpoint `tS` seconds along drawnPathLoop(path, speedMps) (rounded_loop.hpp), with the
/// path's velocity and acceleration. One point is a fixed setpoint; an empty path is the centre.
Setpoint drawnPathSetpoint(const std::vector<PathPoint>& path, double speedMps, double tS);

/// "hold", "circle", "figure8", "square" → kind; throws std::invalid_argument otherwise.
TrajectoryKind trajectoryKindFromName(const std::string& name);
/// The inverse of trajectoryKindFromName.
std::string trajectoryKindName(TrajectoryKind kind);

}  // namespace ballplate::control
