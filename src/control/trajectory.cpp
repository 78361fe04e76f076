#include "ballplate/control/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ballplate/common/units.hpp"
#include "ballplate/control/rounded_loop.hpp"

namespace ballplate::control {
namespace {

Setpoint circle(const TrajectorySpec& s, double w, double t) {
    const double c = std::cos(w * t);
    const double n = std::sin(w * t);
    const double r = s.radiusM;
    return {s.centreXM + r * c, s.centreYM + r * n, -r * w * n,
            r * w * c,          -r * w * w * c,     -r * w * w * n};
}

// Lemniscate of Gerono: x = r·sin ωt, y = (r/2)·sin 2ωt, starting at the centre.
Setpoint figureEight(const TrajectorySpec& s, double w, double t) {
    const double r = s.radiusM;
    return {s.centreXM + r * std::sin(w * t), s.centreYM + 0.5 * r * std::sin(2.0 * w * t),
            r * w * std::cos(w * t),          r * w * std::cos(2.0 * w * t),
            -r * w * w * std::sin(w * t),     -2.0 * r * w * w * std::sin(2.0 * w * t)};
}

// Constant speed round a square of half-side r, anticlockwise from near (+r, −r), its corners
// rounded so that turning them asks at most kCornerAccelerationMps2 of the ball.
Setpoint square(const TrajectorySpec& s, double t) {
    const double r = s.radiusM;
    const double nominalSpeed = 8.0 * r / s.periodS;
    const RoundedLoop loop({{s.centreXM + r, s.centreYM - r},
                            {s.centreXM + r, s.centreYM + r},
                            {s.centreXM - r, s.centreYM + r},
                            {s.centreXM - r, s.centreYM - r}},
                           cornerRadiusFor(nominalSpeed, kCornerAccelerationMps2));
    const double speed = loop.lengthM() / s.periodS;
    return loop.at(speed * t, speed);
}

}  // namespace

std::string TrajectorySpec::validate() const {
    if (!std::isfinite(centreXM) || !std::isfinite(centreYM))
        return "centre must be finite";
    if (!std::isfinite(radiusM) || radiusM <= 0.0 || radiusM > 0.15) {
        return "radius must be in (0, 0.15] m";
    }
    if (!std::isfinite(periodS) || periodS < 0.5)
        return "period must be at least 0.5 s";
    return {};
}

Setpoint trajectorySetpoint(const TrajectorySpec& spec, double tS) {
    const double w = 2.0 * kPi / spec.periodS;
    switch (spec.kind) {
        case TrajectoryKind::Circle:
            return circle(spec, w, tS);
        case TrajectoryKind::FigureEight:
            return figureEight(spec, w, tS);
        case TrajectoryKind::Square:
            return square(spec, tS);
        case TrajectoryKind::Hold:
            break;
    }
    return {spec.centreXM, spec.centreYM};
}

std::vector<PathPoint> trajectoryOutline(const TrajectorySpec& spec, int points) {
    std::vector<PathPoint> outline;
    for (int i = 0; i < points; ++i) {
        const Setpoint sp = trajectorySetpoint(spec, spec.periodS * i / points);
        outline.push_back({sp.xM, sp.yM});
    }
    return outline;
}

RoundedLoop drawnPathLoop(const std::vector<PathPoint>& path, double speedMps) {
    // A hand-drawn stroke has corners no ball can turn at speed: round them like the square's.
    return RoundedLoop(path,
                       speedMps > 0.0 ? cornerRadiusFor(speedMps, kCornerAccelerationMps2) : 0.0);
}

Setpoint drawnPathSetpoint(const std::vector<PathPoint>& path, double speedMps, double tS) {
    if (path.empty())
        return {};
    if (!(speedMps > 0.0) || !std::isfinite(tS))
        return {path.front().xM, path.front().yM};
    return drawnPathLoop(path, speedMps).at(speedMps * std::max(0.0, tS), speedMps);
}

TrajectoryKind trajectoryKindFromName(const std::string& name) {
    if (name == "hold")
        return TrajectoryKind::Hold;
    if (name == "circle")
        return TrajectoryKind::Circle;
    if (name == "figure8")
        return TrajectoryKind::FigureEight;
    if (name == "square")
        return TrajectoryKind::Square;
    throw std::invalid_argument("unknown trajectory '" + name +
                                "' (expected hold, circle, figure8 or square)");
}

std::string trajectoryKindName(TrajectoryKind kind) {
    switch (kind) {
        case TrajectoryKind::Circle:
            return "circle";
        case TrajectoryKind::FigureEight:
            return "figure8";
        case TrajectoryKind::Square:
            return "square";
        case TrajectoryKind::Hold:
            break;
    }
    return "hold";
}

}  // namespace ballplate::control
