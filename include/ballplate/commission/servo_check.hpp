#pragma once

#include <array>
#include <string>
#include <vector>

#include "ballplate/commission/plate_probe.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"

namespace ballplate::commission {

/// Which servo each channel of the rig file really moves, and which way.
struct ServoCheck {
    /// Per servo of the rig file (by its channel): the servo that moved, 0..2, or −1 for none.
    std::array<int, 3> movedServo{-1, -1, -1};
    /// How far that servo's horn turned for the check's pulse step, degrees (signed).
    std::array<double, 3> movedDeg{};
    /// The servo turns against the rig file's direction.
    std::array<bool, 3> reversed{};
    /// What is wrong, for people ("servo 2 is on channel 0"); empty when all is as the file says.
    std::vector<std::string> findings;
    /// The rig file with channels and directions put right (only when the findings say how).
    std::optional<config::RigConfig> fixed;

    bool allRight() const { return findings.empty(); }
};

/// Steps each channel of `rig` by a few degrees and back, the plate's pose read by `probe`.
/// Fails when the camera cannot see the plate.
Result<ServoCheck> checkServos(PlateProbe& probe, const config::RigConfig& rig);

}  // namespace ballplate::commission
