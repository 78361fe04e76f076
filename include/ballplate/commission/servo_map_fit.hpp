#pragma once

#include <array>

#include "ballplate/commission/plate_probe.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::commission {

/// Each servo's pulse ↔ horn angle map, fitted to poses the camera measured.
struct ServoMapFit {
    config::RigConfig fitted;                  ///< the rig file with the fitted maps and play
    std::array<double, 3> levelPulseUs{};      ///< the pulse that puts each horn level
    std::array<double, 3> usPerDeg{};          ///< pulse per degree of horn, signed by direction
    std::array<double, 3> residualBeforeUs{};  ///< RMS of the old map against the poses
    std::array<double, 3> residualAfterUs{};   ///< and of the fitted one
    std::array<double, 3> playDeg{};           ///< mean dead band and gear play on reversals
    int poses = 0;                             ///< poses measured
};

/// The gears' backlash in `playDeg` seen on reversals, less the servo's dead band (0 if the
/// dead band alone explains it, at most the 5° a rig file holds).
double backlashFromPlayDeg(double playDeg, const kinematics::ServoCalibration& servo);

/// `rig` with each servo's backlash as the sweep finds it on `twin` (its gears' play, and the
/// part of its dead band the file does not know of): the rig file commissioning writes, for
/// benches and tests of drawn rigs that were never swept.
config::RigConfig withBacklashOf(const config::RigConfig& rig, const twin::TwinParams& twin);

/// Sweeps a grid of tilts (±`sweepDeg` on each axis, `side`² poses) and two heights, each
/// approached from both sides, and fits pulse = level pulse + slope·γ per servo by least
/// squares. Needs the probe's height datum (findLevelTrims sets it). Fails when fewer than 6
/// poses can be measured. The fitted rig file also takes each servo's backlash from the play
/// seen, for the pulse planner to take up on reversals.
Result<ServoMapFit> fitServoMaps(PlateProbe& probe, const config::RigConfig& rig,
                                 double sweepDeg = 12.0, int side = 5);

}  // namespace ballplate::commission
