#pragma once

#include <array>

#include "ballplate/commission/plate_probe.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/kinematics/geometry.hpp"

namespace ballplate::commission::detail {

/// A pose measured once approached from above and once from below (in pulse), so that the
/// servos' dead band and gear play cancel in the mean and show in the difference.
struct TwoSidedReading {
    StillReading mean;                  ///< tilt, height and horn angles averaged
    kinematics::ServoAngles playRad{};  ///< from above minus from below, per servo
    std::array<double, 3> pulsesUs{};   ///< what the PCA9685 output at the pose
};

/// How long a servo needs to reach a nearby pose and stop shaking, and frames to average.
inline constexpr double kSettleS = 0.3;
inline constexpr int kStillFrames = 8;
/// The detour before each approach, in µs (about 2.7° of shaft on a standard servo).
inline constexpr double kApproachUs = 30.0;

/// Measures the plate at `pulsesUs` from both sides.
Result<TwoSidedReading> readBothSides(PlateProbe& probe, const std::array<double, 3>& pulsesUs);

/// Commands `rig`'s level pose and takes the plate there as the neutral height (heights are
/// relative to it from then on).
Result<bool> establishHeightDatum(PlateProbe& probe, const config::RigConfig& rig);
/// establishHeightDatum unless the probe has a datum already.
Result<bool> ensureHeightDatum(PlateProbe& probe, const config::RigConfig& rig);

}  // namespace ballplate::commission::detail
