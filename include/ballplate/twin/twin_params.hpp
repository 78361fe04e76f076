#pragma once

#include <array>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace ballplate::config {
class JsonFields;
}

namespace ballplate::twin {

/// The digital twin's physical limits; defaults are the real parts' figures (calib/README.md).
struct TwinParams {
    double physicsStepS = 0.0005;     ///< fixed RK4 step for the ball
    double rollingDampingPerS = 0.0;  ///< the thesis's plant has no friction
    /// The share of gravity's pull along the plate that accelerates the rolling ball:
    /// 1/(1 + I/(m·r²)), 3/5 for the thesis's hollow ball (5/7 for a solid one).
    double ballRollingFraction = 0.6;
    double servoSpeedDegPerS = 60.0 / 0.17;  ///< MG996R: 0.17 s per 60°
    double servoResponseS = 0.015;           ///< servo's own position loop near the target
    double servoDeadBandUs = 5.0;            ///< MG996R dead band
    double servoBacklashDeg = 0.5;           ///< gear play at the horn
    std::array<double, 3> servoTrimErrorDeg{0.0, 0.0, 0.0};  ///< true horn level minus configured
    /// True µs per degree over the configured, per servo (a servo whose pulse map is off).
    std::array<double, 3> servoPulseScale{1.0, 1.0, 1.0};
    /// True pulse at shaft 0° minus the configured one, per servo.
    std::array<double, 3> servoPulseOffsetUs{0.0, 0.0, 0.0};
    /// The PCA9685 channel each servo is really plugged into; −1: where the rig file says.
    std::array<int, 3> servoChannels{-1, -1, -1};
    /// Servos mounted the other way round from the rig file's direction, each horn set level at
    /// the file's level pulse (so the rig levels, and every move from there goes the wrong way).
    std::array<bool, 3> servoReversed{false, false, false};
    double pwmFrequencyHz = 50.0;         ///< PCA9685 output (and servo update) rate
    double pca9685OscillatorHz = 25.0e6;  ///< PCA9685 internal clock
    double cameraFps = 30.0;
    double cameraLatencyS = 0.050;  ///< exposure to measurement available
    /// Per-axis standard deviation of the model sensor's ball position: the vision's whole ball
    /// error (offsets counted as noise) on the independent ray-traced test frames, per axis RMS.
    double cameraNoiseM = 0.00021;
    /// Sensor noise of a rendered camera frame (`"sensor": "rendered"`), 1σ in 8-bit levels.
    double cameraImageNoiseLevels = 2.0;
    double linkLatencyS = 0.003;  ///< host to PCA9685 register (a 30-byte line at 115200)

    /// Empty when usable, otherwise the first problem, naming the field.
    std::string validate() const;
};

/// Applies the overrides in a scenario's "twin" object (keys as in the JSON names above, in
/// snake case with units); unknown keys or bad values throw config::ConfigError.
void applyTwinOverrides(const config::JsonFields& overrides, TwinParams& params);

/// The twin parameter file's schema version this build reads.
inline constexpr int kTwinFileSchemaVersion = 1;

/// Reads a twin parameter file: {"schema_version": 1, "twin": {…}}, the "twin" object as in a
/// scenario, over the defaults; throws config::ConfigError naming the file and field.
TwinParams loadTwinParamsFile(const std::string& path);
/// The same from JSON text that came from `sourceName`.
TwinParams parseTwinParams(const nlohmann::json& json, const std::string& sourceName);
/// Every parameter of `params` as a twin parameter file.
nlohmann::json twinParamsJson(const TwinParams& params);

}  // namespace ballplate::twin
