#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ballplate/twin/twin_params.hpp"

namespace ballplate::twin {

/// The spread of rigs a bench can show, each part's figure drawn uniformly over its range.
struct TwinRanges {
    double cameraLatencyMinS = 0.020, cameraLatencyMaxS = 0.180;
    double cameraFpsMin = 15.0, cameraFpsMax = 120.0;
    double servoSpeedMinDegPerS = 150.0, servoSpeedMaxDegPerS = 600.0;
    double backlashMaxDeg = 2.0;
    double deadBandMinUs = 2.0, deadBandMaxUs = 12.0;
    double hornTrimMaxDeg = 1.5;  ///< each horn's true level is off by up to this either way
    double rollingDampingMinPerS = 0.1, rollingDampingMaxPerS = 0.6;
    double pulseScaleMaxShare = 0.04;  ///< one servo's µs per degree is off by up to this share
};

/// `count` twins drawn from `ranges` with `seed`: the same seed gives the same twins on every
/// machine. Everything not in the ranges keeps the twin's defaults.
std::vector<TwinParams> drawTwins(int count, std::uint64_t seed, const TwinRanges& ranges = {});

/// A twin's drawn figures in one line, for reports ("52 ms, 38 fps, 310°/s, …").
std::string describeDrawnTwin(const TwinParams& twin);

}  // namespace ballplate::twin
