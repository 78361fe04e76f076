#pragma once

#include <array>

#include "ballplate/commission/plate_probe.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"

namespace ballplate::commission {

/// The horn-level angles that make "level" level, as the camera measured it.
struct LevelTrims {
    config::RigConfig trimmed;              ///< the rig file with the new horn-level angles
    std::array<double, 3> correctionDeg{};  ///< new minus old horn-level angle, per servo
    double initialTiltDeg = 0.0;            ///< the level command's tilt before
    double residualTiltDeg = 0.0;           ///< and after
    /// The plate tilt one PCA9685 step of one servo gives near level: each pulse is rounded by
    /// up to half a step and three roundings can add up to this, so a residual within it is as
    /// level as the pulses can set the plate.
    double pwmStepTiltDeg = 0.0;
    double spreadDeg = 0.0;           ///< the frames' spread in the last reading
    std::array<double, 3> playDeg{};  ///< dead band and gear play seen at level
    int iterations = 0;
};

/// Commands level, measures the pose from both sides, corrects each servo's horn-level angle by
/// the difference between the horn angle the seen pose needs and the one the rig file gives
/// the pulse really sent, and repeats until the corrections are below what the camera resolves,
/// the pulses come back to a pattern already sent (the corrections stepping across level by a
/// tick), or `maxIterations`; the levellest reading's trims are kept. The residual tilt left is
/// what the PCA9685's pulse steps allow. Only
/// the tilt is corrected: the camera cannot see the plate's height, so the corrections keep it
/// where it was. Sets the probe's height datum.
Result<LevelTrims> findLevelTrims(PlateProbe& probe, const config::RigConfig& rig,
                                  int maxIterations = 5);

/// The largest plate tilt one PCA9685 step (one tick of the pulse) of one servo gives at level.
double pwmStepTiltDeg(const config::RigConfig& rig);

/// The angle between a tilt's normal and the vertical, in degrees.
double tiltMagnitudeDeg(const kinematics::Tilt& tilt);

}  // namespace ballplate::commission
