#include "ballplate/control/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ballplate/common/units.hpp"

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

// Constant speed round a square of half-side r, anticlockwise from (+r, −r); corners have no
// acceleration term because they are instantaneous turns.
Setpoint square(const TrajectorySpec& s, double t) {
    const double r = s.radiusM;
    const double side = s.periodS / 4.0;
    const double phase = std::fmod(std::fmod(t, s.periodS) + s.periodS, s.periodS);
    const int leg = std::min(3, static_cast<int>(phase / side));
    const double f = (phase - leg * side) / side;  // 0..1 along this side
    const double speed = 2.0 * r / side;
    static constexpr double kStart[4][2] = {{1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
    static constexpr double kDir[4][2] = {{0, 1}, {-1, 0}, {0, -1}, {1, 0}};
    return {s.centreXM + r * kStart[leg][0] + 2.0 * r * f * kDir[leg][0],
            s.centreYM + r * kStart[leg][1] + 2.0 * r * f * kDir[leg][1],
            speed * kDir[leg][0],
            speed * kDir[leg][1],
            0.0,
            0.0};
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

Setpoint drawnPathSetpoint(const std::vector<PathPoint>& path, double speedMps, double tS) {
    Setpoint out;
    if (path.empty())
        return out;
    out.xM = path.front().xM;
    out.yM = path.front().yM;
    std::vector<double> lengths;
    double total = 0.0;
    for (std::size_t i = 0; i < path.size(); ++i) {
        const PathPoint& a = path[i];
        const PathPoint& b = path[(i + 1) % path.size()];
        lengths.push_back(std::hypot(b.xM - a.xM, b.yM - a.yM));
        total += lengths.back();
    }
    if (total <= 0.0 || !(speedMps > 0.0) || !std::isfinite(tS))
        return out;
    double along = std::fmod(std::max(0.0, tS) * speedMps, total);
    for (std::size_t i = 0; i < path.size(); ++i) {
        if (along > lengths[i] || lengths[i] <= 0.0) {
            along -= lengths[i];
            continue;
        }
        const PathPoint& a = path[i];
        const PathPoint& b = path[(i + 1) % path.size()];
        const double ux = (b.xM - a.xM) / lengths[i], uy = (b.yM - a.yM) / lengths[i];
        out.xM = a.xM + ux * along;
        out.yM = a.yM + uy * along;
        out.vxMps = ux * speedMps;
        out.vyMps = uy * speedMps;
        break;
    }
    return out;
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
