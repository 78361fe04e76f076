#pragma once

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "ballplate/kinematics/geometry.hpp"
#include "ballplate/kinematics/reachable_tilt.hpp"
#include "ballplate/kinematics/servo_map.hpp"

namespace ballplate::config {

/// The rig file's schema version this build reads.
inline constexpr int kRigSchemaVersion = 1;

/// Everything `calib/rig.json` says about the rig: geometry, limits and servo calibration.
struct RigConfig {
    kinematics::RigGeometry geometry;
    double tiltLimitRad = 0.0;         ///< the most the plate may tilt from level, any direction
    double pwmFrequencyHz = 0.0;       ///< PCA9685 output frequency
    double pca9685OscillatorHz = 0.0;  ///< PCA9685 clock as trimmed (25 MHz nominal)
    double ballRadiusM = 0.0;  ///< the ball's radius (its centre is this far above the plate)
    /// How fast the rolling ball loses speed by itself on this plate, per second (its
    /// acceleration less gravity's is −this·v), as commissioning fits it (absent: not measured,
    /// taken as 0).
    std::optional<double> rollingDampingPerS;
    /// The rig's camera, exposure to frame arrival, as commissioning measured it; used for
    /// frames the camera does not stamp itself (absent: unknown, taken as 0).
    std::optional<double> cameraLatencyS;
    std::array<kinematics::ServoCalibration, 3> servos{};

    /// The horn angles of the level plate at the neutral height (exact IK; the loader checked
    /// the level pose is reachable).
    kinematics::ServoAngles levelServoRad() const;
    /// The PCA9685 channels of servos 1 to 3.
    std::array<int, 3> channels() const {
        return {servos[0].channel, servos[1].channel, servos[2].channel};
    }
    /// The servo map built from `servos`.
    kinematics::ServoMap servoMap() const { return kinematics::ServoMap(servos); }
    /// The reachable tilt set at the neutral height.
    kinematics::ReachableTilt reachableTilt() const {
        return kinematics::ReachableTilt(geometry, servoMap(), tiltLimitRad,
                                         geometry.neutralHeightM);
    }
};

/// Reads and validates a rig file; throws ConfigError naming the file, field and problem.
RigConfig loadRigConfig(const std::string& path);

/// Validates rig JSON that came from `sourceName`; throws ConfigError on any problem.
RigConfig parseRigConfig(const nlohmann::json& json, const std::string& sourceName);

/// The rig file's JSON for `config` (parseRigConfig reads it back unchanged).
nlohmann::json rigConfigJson(const RigConfig& config);

/// Writes `config` to `path` atomically after checking it reads back; an existing file is kept
/// as `path`.bak first. Returns whether there was one to keep. Throws ConfigError (and leaves
/// the old file) on any problem.
bool saveRigConfig(const std::string& path, const RigConfig& config);

}  // namespace ballplate::config
