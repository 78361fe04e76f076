#pragma once

#include <array>

#include "ballplate/commission/plate_probe.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"

namespace ballplate::commission {

/// Each servo's pulse ↔ horn angle map, fitted to poses the camera measured.
struct ServoMapFit {
    config::RigConfig fitted;                  ///< the rig file with the fitted maps
    std::array<double, 3> levelPulseUs{};      ///< the pulse that puts each horn level
    std::array<double, 3> usPerDeg{};          ///< pulse per degree of horn, signed by direction
    std::array<double, 3> residualBeforeUs{};  ///< RMS of the old map against the poses
    std::array<double, 3> residualAfterUs{};   ///< and of the fitted one
    std::array<double, 3> playDeg{};           ///< mean dead band and gear play on reversals
    int poses = 0;                             ///< poses measured
};

/// Sweeps a grid of tilts (±`sweepDeg` on each axis, `side`² poses) and two heights, each
/// approached from both sides, and fits pulse = level pulse + slope·γ per servo by least
/// squares. Needs the probe's height datum (findLevelTrims sets it). Fails when fewer than 6
/// poses can be measured.
Result<ServoMapFit> fitServoMaps(PlateProbe& probe, const config::RigConfig& rig,
                                 double sweepDeg = 12.0, int side = 5);

}  // namespace ballplate::commission
