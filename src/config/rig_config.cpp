#include "ballplate/config/rig_config.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::config {
namespace {

kinematics::RigGeometry readGeometry(const JsonFields& fields) {
    kinematics::RigGeometry g;
    g.baseJointRadiusM = fields.positive("base_joint_radius_m");
    g.plateJointRadiusM = fields.positive("plate_joint_radius_m");
    g.hornLengthM = fields.positive("horn_length_m");
    g.rodLengthM = fields.positive("rod_length_m");
    g.neutralHeightM = fields.positive("neutral_height_m");
    g.plateRadiusM = fields.numberIn("plate_radius_m", 0.01, 0.5, "m");
    fields.rejectUnknownKeys();
    if (g.plateRadiusM < g.plateJointRadiusM) {
        fields.fail("plate_radius_m",
                    "smaller than plate_joint_radius_m: the joints would be off the plate");
    }
    const auto level = kinematics::solveExactIk(g, {}, g.neutralHeightM);
    if (!level)
        fields.fail("neutral_height_m", "the plate cannot be level here: " + level.error());
    return g;
}

kinematics::ServoCalibration readServo(const JsonFields& fields) {
    kinematics::ServoCalibration s;
    s.channel = fields.integer("channel");
    if (s.channel < 0 || s.channel > 15)
        fields.fail("channel", "must be a PCA9685 channel 0..15");
    s.hornLevelDeg = fields.number("horn_level_deg");
    s.direction = fields.integer("direction");
    if (s.direction != 1 && s.direction != -1)
        fields.fail("direction", "must be 1 or -1");
    s.pulseAtZeroDegUs = fields.number("pulse_at_zero_deg_us");
    s.usPerDeg = fields.positive("us_per_deg");
    s.pulseMinUs = fields.positive("pulse_min_us");
    s.pulseMaxUs = fields.positive("pulse_max_us");
    if (s.pulseMinUs >= s.pulseMaxUs)
        fields.fail("pulse_max_us", "must exceed pulse_min_us");
    if (s.pulseMinUs < 400.0 || s.pulseMaxUs > 2600.0) {
        fields.fail("pulse_min_us", "pulse range must lie within 400..2600 us for a hobby servo");
    }
    s.backlashDeg = fields.number("backlash_deg");
    if (s.backlashDeg < 0.0 || s.backlashDeg > 5.0)
        fields.fail("backlash_deg", "must be 0..5 deg");
    s.deadBandUs = fields.number("dead_band_us");
    if (s.deadBandUs < 0.0 || s.deadBandUs > 50.0)
        fields.fail("dead_band_us", "must be 0..50 us");
    fields.rejectUnknownKeys();
    return s;
}

}  // namespace

RigConfig parseRigConfig(const nlohmann::json& json, const std::string& sourceName) {
    const JsonFields root(json, sourceName);
    root.requireSchemaVersion(kRigSchemaVersion);
    RigConfig config;
    config.geometry = readGeometry(root.object("geometry"));

    const JsonFields limits = root.object("limits");
    const double tiltDeg = limits.positive("tilt_limit_deg");
    if (tiltDeg > 45.0)
        limits.fail("tilt_limit_deg", "must be at most 45 deg");
    config.tiltLimitRad = degToRad(tiltDeg);
    limits.rejectUnknownKeys();

    config.pwmFrequencyHz = root.positive("pwm_frequency_hz");
    if (config.pwmFrequencyHz < 24.0 || config.pwmFrequencyHz > 200.0) {
        root.fail("pwm_frequency_hz", "servos need 24..200 Hz");
    }
    config.pca9685OscillatorHz = root.positive("pca9685_oscillator_hz");
    if (config.pca9685OscillatorHz < 20e6 || config.pca9685OscillatorHz > 30e6) {
        root.fail("pca9685_oscillator_hz", "must be 20..30 MHz (25 MHz nominal)");
    }
    config.ballRadiusM = root.numberIn("ball_radius_m", 0.002, 0.1, "m");
    if (root.has("rolling_damping_per_s"))
        config.rollingDampingPerS = root.numberIn("rolling_damping_per_s", 0.0, 5.0, "/s");
    if (root.has("camera_latency_s")) {
        const double latency = root.number("camera_latency_s");
        if (latency < 0.0 || latency > 1.0)
            root.fail("camera_latency_s", "must be 0..1 s");
        config.cameraLatencyS = latency;
    }

    const std::vector<JsonFields> servos = root.objects("servos");
    if (servos.size() != 3)
        root.fail("servos", "needs exactly 3 entries, servo 1 to 3");
    std::set<int> channels;
    for (int i = 0; i < 3; ++i) {
        config.servos[i] = readServo(servos[i]);
        if (!channels.insert(config.servos[i].channel).second) {
            servos[i].fail("channel", "used by another servo");
        }
    }
    root.rejectUnknownKeys();

    const kinematics::ServoMap map = config.servoMap();
    const auto level =
        kinematics::solveExactIk(config.geometry, {}, config.geometry.neutralHeightM);
    const auto pulses = map.pulsesUsFor(level.value().servoRad);
    if (!pulses)
        root.fail("servos", "the level pose is outside the pulse range: " + pulses.error());
    return config;
}

kinematics::ServoAngles RigConfig::levelServoRad() const {
    return kinematics::solveExactIk(geometry, {}, geometry.neutralHeightM).value().servoRad;
}

nlohmann::json rigConfigJson(const RigConfig& config) {
    const kinematics::RigGeometry& g = config.geometry;
    nlohmann::json servos = nlohmann::json::array();
    for (const kinematics::ServoCalibration& s : config.servos) {
        servos.push_back({{"channel", s.channel},
                          {"horn_level_deg", s.hornLevelDeg},
                          {"direction", s.direction},
                          {"pulse_at_zero_deg_us", s.pulseAtZeroDegUs},
                          {"us_per_deg", s.usPerDeg},
                          {"pulse_min_us", s.pulseMinUs},
                          {"pulse_max_us", s.pulseMaxUs},
                          {"backlash_deg", s.backlashDeg},
                          {"dead_band_us", s.deadBandUs}});
    }
    nlohmann::json json = {{"schema_version", kRigSchemaVersion},
                           {"geometry",
                            {{"base_joint_radius_m", g.baseJointRadiusM},
                             {"plate_joint_radius_m", g.plateJointRadiusM},
                             {"horn_length_m", g.hornLengthM},
                             {"rod_length_m", g.rodLengthM},
                             {"neutral_height_m", g.neutralHeightM},
                             {"plate_radius_m", g.plateRadiusM}}},
                           {"limits", {{"tilt_limit_deg", radToDeg(config.tiltLimitRad)}}},
                           {"pwm_frequency_hz", config.pwmFrequencyHz},
                           {"pca9685_oscillator_hz", config.pca9685OscillatorHz},
                           {"ball_radius_m", config.ballRadiusM},
                           {"servos", servos}};
    if (config.cameraLatencyS)
        json["camera_latency_s"] = *config.cameraLatencyS;
    if (config.rollingDampingPerS)
        json["rolling_damping_per_s"] = *config.rollingDampingPerS;
    return json;
}

bool saveRigConfig(const std::string& path, const RigConfig& config) {
    const nlohmann::json json = rigConfigJson(config);
    parseRigConfig(json, path);  // never write a file the loader would refuse
    const bool replacing = std::filesystem::exists(path);
    if (replacing) {
        std::error_code error;
        std::filesystem::copy_file(path, path + ".bak",
                                   std::filesystem::copy_options::overwrite_existing, error);
        if (error)
            throw ConfigError(path + ": cannot keep a backup as " + path +
                              ".bak: " + error.message());
    }
    writeFileAtomically(path, json.dump(2) + "\n");
    common::logEvent(common::LogLevel::Info, "config",
                     "rig file written: " + path +
                         (replacing ? " (the old one kept as " + path + ".bak)" : " (new)"));
    return replacing;
}

RigConfig loadRigConfig(const std::string& path) {
    return parseRigConfig(readJsonFile(path), path);
}

}  // namespace ballplate::config
