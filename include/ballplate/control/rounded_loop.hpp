#pragma once

#include <vector>

#include "ballplate/control/setpoint.hpp"
#include "ballplate/control/trajectory.hpp"

namespace ballplate::control {

/// A closed polyline whose corners are replaced by circular arcs, so that a ball following it
/// at constant speed needs a bounded acceleration (v²/r on the arcs) instead of an instant turn.
class RoundedLoop {
  public:
    /// The loop through `corners` (the last joins the first) with arcs of `cornerRadiusM`, each
    /// shrunk where the sides are too short to hold it. Repeated points are dropped.
    RoundedLoop(const std::vector<PathPoint>& corners, double cornerRadiusM);

    double lengthM() const { return lengthM_; }
    /// How long one lap takes walked at `speedMps` (> 0).
    double lapS(double speedMps) const { return lengthM_ / speedMps; }
    /// The setpoint `alongM` along the loop (wrapping round) moving at `speedMps`: position,
    /// velocity, and the centripetal acceleration on the arcs.
    Setpoint at(double alongM, double speedMps) const;

  private:
    struct Piece {
        bool arc = false;
        PathPoint start;                               // line: its start; arc: its centre
        double dirX = 0, dirY = 0;                     // line: unit direction
        double radiusM = 0, startAngle = 0, turn = 0;  // arc: radius, first angle, ±1
        double lengthM = 0;
    };
    std::vector<Piece> pieces_;
    double lengthM_ = 0.0;
};

/// The corner radius that keeps a path walked at `speedMps` within `maxAccelerationMps2` on
/// its arcs.
inline double cornerRadiusFor(double speedMps, double maxAccelerationMps2) {
    return speedMps * speedMps / maxAccelerationMps2;
}

/// A drawn path as followed at `speedMps` and round again (the last point joins the first): its
/// corners rounded so turning them asks at most kCornerAccelerationMps2 of the ball.
RoundedLoop drawnPathLoop(const std::vector<PathPoint>& path, double speedMps);

}  // namespace ballplate::control
