#include "ballplate/twin/twin_params.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::twin {
namespace {

// A per-servo list of three numbers, if the overrides have it.
void readTriple(const config::JsonFields& o, const std::string& key, std::array<double, 3>& out) {
    if (!o.has(key))
        return;
    const auto values = o.numbers(key);
    if (values.size() != 3)
        o.fail(key, "needs 3 numbers, servo 1 to 3");
    for (int i = 0; i < 3; ++i)
        out[i] = values[i];
}

}  // namespace

std::string TwinParams::validate() const {
    auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
    auto nonNegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
    // Below 50 µs a run costs more than it tells (the servos' PWM frame is 20 ms).
    if (!(physicsStepS >= 5e-5) || physicsStepS > 0.005)
        return "physics_step_s must be in [0.00005, 0.005]";
    if (!nonNegative(rollingDampingPerS) || rollingDampingPerS > 20.0)
        return "rolling_damping_per_s must be 0..20";
    if (!std::isfinite(ballRollingFraction) || ballRollingFraction < 0.4 ||
        ballRollingFraction > 1.0)
        return "ball_rolling_fraction must be 0.4..1 (3/5 hollow, 5/7 solid)";
    // A hobby servo turns at 50–2000 °/s and answers within a second.
    if (!positive(servoSpeedDegPerS) || servoSpeedDegPerS < 10.0 || servoSpeedDegPerS > 5000.0)
        return "servo_speed_deg_per_s must be 10..5000";
    if (!positive(servoResponseS) || servoResponseS > 1.0)
        return "servo_response_s must be in (0, 1]";
    if (!nonNegative(servoDeadBandUs) || servoDeadBandUs > 100.0)
        return "servo_dead_band_us must be 0..100";
    if (!nonNegative(servoBacklashDeg) || servoBacklashDeg > 10.0)
        return "servo_backlash_deg must be 0..10";
    for (double e : servoTrimErrorDeg) {
        if (!std::isfinite(e) || std::abs(e) > 10.0)
            return "servo_trim_error_deg must be within ±10";
    }
    for (double scale : servoPulseScale) {
        if (!std::isfinite(scale) || scale < 0.5 || scale > 2.0)
            return "servo_pulse_scale must be within 0.5..2";
    }
    for (double offset : servoPulseOffsetUs) {
        if (!std::isfinite(offset) || std::abs(offset) > 200.0)
            return "servo_pulse_offset_us must be within ±200";
    }
    const bool asConfigured = servoChannels == std::array<int, 3>{-1, -1, -1};
    for (int i = 0; i < 3 && !asConfigured; ++i) {
        if (servoChannels[i] < 0 || servoChannels[i] > 15)
            return "servo_channels must be PCA9685 channels 0..15 (or all -1)";
        for (int j = 0; j < i; ++j) {
            if (servoChannels[i] == servoChannels[j])
                return "servo_channels must differ from each other";
        }
    }
    if (!positive(pwmFrequencyHz) || pwmFrequencyHz < 24.0 || pwmFrequencyHz > 200.0) {
        return "pwm_frequency_hz must be 24..200";
    }
    // The PCA9685's internal oscillator is 25 MHz ±1 MHz or so; an external clock is at most
    // 50 MHz.
    if (!positive(pca9685OscillatorHz) || pca9685OscillatorHz < 1e6 || pca9685OscillatorHz > 50e6)
        return "pca9685_oscillator_hz must be 1e6..5e7";
    if (!positive(cameraFps) || cameraFps > 1000.0)
        return "camera_fps must be in (0, 1000]";
    if (!nonNegative(cameraLatencyS) || cameraLatencyS > 1.0)
        return "camera_latency_s must be 0..1";
    if (!nonNegative(cameraNoiseM) || cameraNoiseM > 0.05)
        return "camera_noise_m must be 0..0.05";
    if (!nonNegative(cameraImageNoiseLevels) || cameraImageNoiseLevels > 64.0)
        return "camera_image_noise_levels must be 0..64";
    if (!nonNegative(linkLatencyS) || linkLatencyS > 1.0)
        return "link_latency_s must be 0..1";
    return {};
}

void applyTwinOverrides(const config::JsonFields& o, TwinParams& p) {
    p.physicsStepS = o.numberOr("physics_step_s", p.physicsStepS);
    p.rollingDampingPerS = o.numberOr("rolling_damping_per_s", p.rollingDampingPerS);
    p.ballRollingFraction = o.numberOr("ball_rolling_fraction", p.ballRollingFraction);
    p.servoSpeedDegPerS = o.numberOr("servo_speed_deg_per_s", p.servoSpeedDegPerS);
    p.servoResponseS = o.numberOr("servo_response_s", p.servoResponseS);
    p.servoDeadBandUs = o.numberOr("servo_dead_band_us", p.servoDeadBandUs);
    p.servoBacklashDeg = o.numberOr("servo_backlash_deg", p.servoBacklashDeg);
    readTriple(o, "servo_trim_error_deg", p.servoTrimErrorDeg);
    readTriple(o, "servo_pulse_scale", p.servoPulseScale);
    readTriple(o, "servo_pulse_offset_us", p.servoPulseOffsetUs);
    if (o.has("servo_channels")) {
        std::array<double, 3> channels{};
        readTriple(o, "servo_channels", channels);
        for (int i = 0; i < 3; ++i) {
            if (channels[i] != std::floor(channels[i]))
                o.fail("servo_channels", "must be whole channel numbers");
            // Checked before the cast: a double outside int's range cast to int is undefined.
            if (channels[i] < -1.0 || channels[i] > 15.0)
                o.fail("servo_channels", "must be PCA9685 channels 0..15 (or all -1)");
            p.servoChannels[i] = static_cast<int>(channels[i]);
        }
    }
    if (o.has("servo_reversed")) {
        std::array<double, 3> reversed{};
        readTriple(o, "servo_reversed", reversed);
        for (int i = 0; i < 3; ++i) {
            if (reversed[i] != 0.0 && reversed[i] != 1.0)
                o.fail("servo_reversed", "must be 0 or 1 per servo");
            p.servoReversed[i] = reversed[i] == 1.0;
        }
    }
    p.pwmFrequencyHz = o.numberOr("pwm_frequency_hz", p.pwmFrequencyHz);
    p.pca9685OscillatorHz = o.numberOr("pca9685_oscillator_hz", p.pca9685OscillatorHz);
    p.cameraFps = o.numberOr("camera_fps", p.cameraFps);
    p.cameraLatencyS = o.numberOr("camera_latency_s", p.cameraLatencyS);
    p.cameraNoiseM = o.numberOr("camera_noise_m", p.cameraNoiseM);
    p.cameraImageNoiseLevels = o.numberOr("camera_image_noise_levels", p.cameraImageNoiseLevels);
    p.linkLatencyS = o.numberOr("link_latency_s", p.linkLatencyS);
    o.rejectUnknownKeys();
    if (auto problem = p.validate(); !problem.empty())
        o.fail("", problem);
}

TwinParams parseTwinParams(const nlohmann::json& json, const std::string& sourceName) {
    const config::JsonFields root(json, sourceName);
    root.requireSchemaVersion(kTwinFileSchemaVersion);
    TwinParams params;
    applyTwinOverrides(root.object("twin"), params);
    root.rejectUnknownKeys();
    return params;
}

TwinParams loadTwinParamsFile(const std::string& path) {
    return parseTwinParams(config::readJsonFile(path), path);
}

nlohmann::json twinParamsJson(const TwinParams& p) {
    const nlohmann::json twin = {
        {"physics_step_s", p.physicsStepS},
        {"rolling_damping_per_s", p.rollingDampingPerS},
        {"ball_rolling_fraction", p.ballRollingFraction},
        {"servo_speed_deg_per_s", p.servoSpeedDegPerS},
        {"servo_response_s", p.servoResponseS},
        {"servo_dead_band_us", p.servoDeadBandUs},
        {"servo_backlash_deg", p.servoBacklashDeg},
        {"servo_trim_error_deg", p.servoTrimErrorDeg},
        {"servo_pulse_scale", p.servoPulseScale},
        {"servo_pulse_offset_us", p.servoPulseOffsetUs},
        {"servo_channels", p.servoChannels},
        {"servo_reversed",
         {p.servoReversed[0] ? 1 : 0, p.servoReversed[1] ? 1 : 0, p.servoReversed[2] ? 1 : 0}},
        {"pwm_frequency_hz", p.pwmFrequencyHz},
        {"pca9685_oscillator_hz", p.pca9685OscillatorHz},
        {"camera_fps", p.cameraFps},
        {"camera_latency_s", p.cameraLatencyS},
        {"camera_noise_m", p.cameraNoiseM},
        {"camera_image_noise_levels", p.cameraImageNoiseLevels},
        {"link_latency_s", p.linkLatencyS},
    };
    return {{"schema_version", kTwinFileSchemaVersion}, {"twin", twin}};
}

}  // namespace ballplate::twin
