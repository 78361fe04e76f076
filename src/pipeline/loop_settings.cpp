#include "ballplate/pipeline/loop_settings.hpp"

#include <cmath>

namespace ballplate::pipeline {
namespace {

constexpr double kMaxTrimUs = 200.0;  // beyond this the horn is on the wrong spline tooth

}  // namespace

std::vector<control::PathPoint> TargetSettings::outline() const {
    std::vector<control::PathPoint> path = drawnPath;
    if (trajectory) {
        const auto lap = control::trajectoryOutline(*trajectory);
        path.insert(path.end(), lap.begin(), lap.end());
    }
    return path;
}

LoopSettings LoopSettings::forRig(const config::RigConfig& rig) {
    LoopSettings settings;
    settings.tiltLimitRad = rig.tiltLimitRad;
    return settings;
}

std::string LoopSettings::validate() const {
    if (auto problem = ball.validate(); !problem.empty())
        return "ball detection: " + problem;
    if (auto problem = gains.validate(); !problem.empty())
        return "gains: " + problem;
    if (!std::isfinite(manualTilt.alphaRad) || !std::isfinite(manualTilt.betaRad))
        return "manual tilt is not a number";
    if (!(tiltLimitRad > 0.0) || tiltLimitRad > 0.35)
        return "tilt limit must be in (0, 20] degrees";
    for (int leg = 0; leg < 3; ++leg) {
        if (!std::isfinite(trimUs[leg]) || std::abs(trimUs[leg]) > kMaxTrimUs)
            return "servo " + std::to_string(leg + 1) + " trim must be within ±200 µs";
    }
    if (!std::isfinite(target.point.xM) || !std::isfinite(target.point.yM))
        return "setpoint is not a number";
    if (target.trajectory) {
        if (auto problem = target.trajectory->validate(); !problem.empty())
            return "path: " + problem;
    }
    for (const auto& p : target.drawnPath) {
        if (!std::isfinite(p.xM) || !std::isfinite(p.yM))
            return "drawn path has a point that is not a number";
    }
    if (!target.drawnPath.empty() &&
        !(target.drawnPathSpeedMps > 0.0 && target.drawnPathSpeedMps <= 1.0))
        return "drawn path speed must be in (0, 1] m/s";
    for (std::size_t i = 0; i < target.sequence.size(); ++i) {
        if (auto problem = target.sequence[i].validate(); !problem.empty())
            return "sequence target " + std::to_string(i + 1) + ": " + problem;
    }
    return {};
}

}  // namespace ballplate::pipeline
