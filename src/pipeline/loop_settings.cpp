#include "ballplate/pipeline/loop_settings.hpp"

#include <cmath>
#include <cstdio>

#include "ballplate/common/units.hpp"

namespace ballplate::pipeline {
namespace {

constexpr double kMaxTrimUs = 200.0;  // beyond this the horn is on the wrong spline tooth

// "name 0.800 → 0.900 unit" when the two differ in what is shown.
void noteChange(std::vector<std::string>* out, const char* name, double before, double after,
                const char* unit, int decimals = 3) {
    char was[32], now[32];
    std::snprintf(was, sizeof was, "%.*f", decimals, before);
    std::snprintf(now, sizeof now, "%.*f", decimals, after);
    if (std::string(was) != now)
        out->push_back(std::string(name) + " " + was + " → " + now +
                       (*unit && std::string(unit) != "°" ? " " : "") + unit);
}

}  // namespace

std::vector<std::string> settingsChanges(const LoopSettings& a, const LoopSettings& b) {
    std::vector<std::string> out;
    auto axis = [&out](const std::string& name, const control::PidGains& was,
                       const control::PidGains& now) {
        noteChange(&out, (name + " Kp").c_str(), was.kpDegPerCm(), now.kpDegPerCm(), "deg/cm");
        noteChange(&out, (name + " Ki").c_str(), was.kiDegPerCmS(), now.kiDegPerCmS(),
                   "deg/(cm·s)");
        noteChange(&out, (name + " Kd").c_str(), was.kdDegSPerCm(), now.kdDegSPerCm(), "deg·s/cm");
    };
    axis("x", a.gains.x, b.gains.x);
    axis("y", a.gains.y, b.gains.y);
    noteChange(&out, "derivative filter", a.gains.x.derivativeFilterS, b.gains.x.derivativeFilterS,
               "s");
    const auto& ea = a.gains.estimator;
    const auto& eb = b.gains.estimator;
    noteChange(&out, "prediction delay", 1000 * ea.actuationDelayS, 1000 * eb.actuationDelayS, "ms",
               1);
    noteChange(&out, "acceleration noise", ea.accelerationNoiseMps2, eb.accelerationNoiseMps2,
               "m/s²");
    noteChange(&out, "bias drift", ea.biasDriftMps2PerRootS, eb.biasDriftMps2PerRootS, "m/s²/√s");
    noteChange(&out, "tilt limit", radToDeg(a.tiltLimitRad), radToDeg(b.tiltLimitRad), "°", 2);
    if (a.plannedMoves != b.plannedMoves)
        out.push_back(b.plannedMoves ? "moves planned" : "moves as plain steps");
    if (a.learnLaps != b.learnLaps)
        out.push_back(b.learnLaps ? "paths learnt lap by lap" : "paths not learnt");
    for (int leg = 0; leg < 3; ++leg)
        noteChange(&out, ("servo " + std::to_string(leg + 1) + " trim").c_str(), a.trimUs[leg],
                   b.trimUs[leg], "µs", 1);
    if (!(a.ball == b.ball)) {
        const auto& h = b.ball.hsv;
        char text[160];
        std::snprintf(text, sizeof text,
                      "ball detection: H %d–%d, S %d–%d, V %d–%d, erode %d, dilate %d, radius "
                      "%.0f–%.0f px",
                      h.hueMin, h.hueMax, h.satMin, h.satMax, h.valMin, h.valMax,
                      b.ball.erodeIterations, b.ball.dilateIterations, b.ball.minRadiusPx,
                      b.ball.maxRadiusPx);
        out.emplace_back(text);
    }
    return out;
}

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
