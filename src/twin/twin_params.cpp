#include "ballplate/twin/twin_params.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::twin {

std::string TwinParams::validate() const {
    auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
    auto nonNegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
    // Below 50 µs a run costs more than it tells (the servos' PWM frame is 20 ms).
    if (!(physicsStepS >= 5e-5) || physicsStepS > 0.005)
        return "physics_step_s must be in [0.00005, 0.005]";
    if (!nonNegative(rollingDampingPerS))
        return "rolling_damping_per_s must be >= 0";
    if (!positive(servoSpeedDegPerS))
        return "servo_speed_deg_per_s must be > 0";
    if (!positive(servoResponseS))
        return "servo_response_s must be > 0";
    if (!nonNegative(servoDeadBandUs))
        return "servo_dead_band_us must be >= 0";
    if (!nonNegative(servoBacklashDeg))
        return "servo_backlash_deg must be >= 0";
    for (double e : servoTrimErrorDeg) {
        if (!std::isfinite(e) || std::abs(e) > 10.0)
            return "servo_trim_error_deg must be within ±10";
    }
    if (!positive(pwmFrequencyHz) || pwmFrequencyHz < 24.0 || pwmFrequencyHz > 200.0) {
        return "pwm_frequency_hz must be 24..200";
    }
    if (!positive(pca9685OscillatorHz))
        return "pca9685_oscillator_hz must be > 0";
    if (!positive(cameraFps) || cameraFps > 1000.0)
        return "camera_fps must be in (0, 1000]";
    if (!nonNegative(cameraLatencyS) || cameraLatencyS > 1.0)
        return "camera_latency_s must be 0..1";
    if (!nonNegative(cameraNoiseM))
        return "camera_noise_m must be >= 0";
    if (!nonNegative(linkLatencyS) || linkLatencyS > 1.0)
        return "link_latency_s must be 0..1";
    return {};
}

void applyTwinOverrides(const config::JsonFields& o, TwinParams& p) {
    p.physicsStepS = o.numberOr("physics_step_s", p.physicsStepS);
    p.rollingDampingPerS = o.numberOr("rolling_damping_per_s", p.rollingDampingPerS);
    p.servoSpeedDegPerS = o.numberOr("servo_speed_deg_per_s", p.servoSpeedDegPerS);
    p.servoResponseS = o.numberOr("servo_response_s", p.servoResponseS);
    p.servoDeadBandUs = o.numberOr("servo_dead_band_us", p.servoDeadBandUs);
    p.servoBacklashDeg = o.numberOr("servo_backlash_deg", p.servoBacklashDeg);
    if (o.has("servo_trim_error_deg")) {
        const auto errors = o.numbers("servo_trim_error_deg");
        if (errors.size() != 3)
            o.fail("servo_trim_error_deg", "needs 3 numbers, servo 1 to 3");
        for (int i = 0; i < 3; ++i)
            p.servoTrimErrorDeg[i] = errors[i];
    }
    p.pwmFrequencyHz = o.numberOr("pwm_frequency_hz", p.pwmFrequencyHz);
    p.pca9685OscillatorHz = o.numberOr("pca9685_oscillator_hz", p.pca9685OscillatorHz);
    p.cameraFps = o.numberOr("camera_fps", p.cameraFps);
    p.cameraLatencyS = o.numberOr("camera_latency_s", p.cameraLatencyS);
    p.cameraNoiseM = o.numberOr("camera_noise_m", p.cameraNoiseM);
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
        {"servo_speed_deg_per_s", p.servoSpeedDegPerS},
        {"servo_response_s", p.servoResponseS},
        {"servo_dead_band_us", p.servoDeadBandUs},
        {"servo_backlash_deg", p.servoBacklashDeg},
        {"servo_trim_error_deg", p.servoTrimErrorDeg},
        {"pwm_frequency_hz", p.pwmFrequencyHz},
        {"pca9685_oscillator_hz", p.pca9685OscillatorHz},
        {"camera_fps", p.cameraFps},
        {"camera_latency_s", p.cameraLatencyS},
        {"camera_noise_m", p.cameraNoiseM},
        {"link_latency_s", p.linkLatencyS},
    };
    return {{"schema_version", kTwinFileSchemaVersion}, {"twin", twin}};
}

}  // namespace ballplate::twin
