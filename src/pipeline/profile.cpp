#include "ballplate/pipeline/profile.hpp"

#include <filesystem>

#include <nlohmann/json.hpp>

#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/settings_json.hpp"
#include "ballplate/twin/scenario.hpp"

namespace ballplate::pipeline {
namespace {

nlohmann::json ballJson(const vision::BallDetectorSettings& b) {
    const auto& h = b.hsv;
    return {{"hue_min", h.hueMin},
            {"hue_max", h.hueMax},
            {"sat_min", h.satMin},
            {"sat_max", h.satMax},
            {"val_min", h.valMin},
            {"val_max", h.valMax},
            {"erode", b.erodeIterations},
            {"dilate", b.dilateIterations},
            {"min_radius_px", b.minRadiusPx},
            {"max_radius_px", b.maxRadiusPx}};
}

void ballFrom(const config::JsonFields& b, vision::BallDetectorSettings* out) {
    out->hsv = {b.integer("hue_min"), b.integer("hue_max"), b.integer("sat_min"),
                b.integer("sat_max"), b.integer("val_min"), b.integer("val_max")};
    out->erodeIterations = b.integer("erode");
    out->dilateIterations = b.integer("dilate");
    // A ball's image radius: a pixel to most of a 4K frame.
    out->minRadiusPx = b.numberIn("min_radius_px", 1.0, 2000.0, "px");
    out->maxRadiusPx = b.numberIn("max_radius_px", 1.0, 2000.0, "px");
    b.rejectUnknownKeys();
}

bool sourceFromName(const std::string& name, FeedKind* kind) {
    for (FeedKind k : {FeedKind::Twin, FeedKind::Camera, FeedKind::Recording}) {
        if (name == feedKindName(k)) {
            *kind = k;
            return true;
        }
    }
    return false;
}

}  // namespace

std::string Profile::validate() const {
    if (auto problem = settings.validate(); !problem.empty())
        return problem;
    if (camera.index < 0 || camera.width < 0 || camera.height < 0 || !(camera.fps >= 0.0))
        return "camera index, size and fps must not be negative";
    if (camera.source == FeedKind::Recording && camera.videoPath.empty())
        return "a video source needs a file";
    return {};
}

namespace {

nlohmann::json sequenceJson(const std::vector<control::SequenceTarget>& targets) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& t : targets)
        list.push_back(twin::sequenceTargetJson(t));
    return list;
}

}  // namespace

std::string profileToJson(const Profile& p) {
    const auto& s = p.settings;
    nlohmann::json j = {{"schema_version", Profile::kSchemaVersion},
                        {"ball", ballJson(s.ball)},
                        {"gains", gainsJson(s.gains)},
                        {"limits", {{"tilt_limit_deg", radToDeg(s.tiltLimitRad)}}},
                        {"planned_moves", s.plannedMoves},
                        {"learn_laps", s.learnLaps},
                        {"sequence", sequenceJson(s.target.sequence)},
                        {"trims_us", s.trimUs},
                        {"camera",
                         {{"source", feedKindName(p.camera.source)},
                          {"index", p.camera.index},
                          {"width", p.camera.width},
                          {"height", p.camera.height},
                          {"fps", p.camera.fps},
                          {"video", p.camera.videoPath}}},
                        {"calibration_file", p.calibrationFile}};
    if (p.levelReference)
        j["level_reference"] = levelReferenceJson(*p.levelReference);
    return j.dump(2) + "\n";
}

Profile loadProfile(const std::string& path) {
    const nlohmann::json json = config::readJsonFile(path);
    if (!json.is_object())
        throw config::ConfigError(path + ": a profile must be a JSON object");
    const config::JsonFields root(json, path);
    root.requireSchemaVersion(Profile::kSchemaVersion);
    Profile p;
    auto& s = p.settings;
    ballFrom(root.object("ball"), &s.ball);
    s.gains = gainsFrom(root.object("gains"));
    {
        const auto l = root.object("limits");
        const double limitDeg = l.positive("tilt_limit_deg");
        if (limitDeg > 20.0)
            l.fail("tilt_limit_deg", "must be at most 20 (the rig's mechanical limit)");
        s.tiltLimitRad = degToRad(limitDeg);
        l.rejectUnknownKeys();
    }
    s.plannedMoves = root.booleanOr("planned_moves", true);
    s.learnLaps = root.booleanOr("learn_laps", false);
    for (const auto& item : root.objectsOr("sequence"))
        s.target.sequence.push_back(twin::parseSequenceTarget(item));
    const auto trims = root.numbers("trims_us");
    if (trims.size() != 3)
        root.fail("trims_us", "needs three values, one per servo");
    for (int i = 0; i < 3; ++i)
        s.trimUs[i] = trims[i];
    {
        const auto c = root.object("camera");
        const std::string source = c.text("source");
        if (!sourceFromName(source, &p.camera.source))
            c.fail("source", "must be twin, camera or video, not '" + source + "'");
        p.camera.index = c.integerIn("index", 0, 63);
        p.camera.width = c.integerIn("width", 16, 16384);
        p.camera.height = c.integerIn("height", 16, 16384);
        p.camera.fps = c.numberIn("fps", 1.0, 1000.0, "frames per second");
        p.camera.videoPath = c.textOr("video", "");
        c.rejectUnknownKeys();
    }
    p.calibrationFile = root.textOr("calibration_file", "");
    // A profile naming files that are not there would start the window on something else.
    if (!p.calibrationFile.empty() &&
        !std::filesystem::exists(config::findDataFile(p.calibrationFile)))
        root.fail("calibration_file", "'" + p.calibrationFile + "' does not exist");
    if (p.camera.source == FeedKind::Recording && !p.camera.videoPath.empty() &&
        !std::filesystem::exists(p.camera.videoPath))
        root.fail("camera.video", "'" + p.camera.videoPath + "' does not exist");
    if (root.has("level_reference"))
        p.levelReference = levelReferenceFrom(root.object("level_reference"));
    root.rejectUnknownKeys();
    if (const std::string problem = p.validate(); !problem.empty())
        throw config::ConfigError(path + ": " + problem);
    return p;
}

void saveProfile(const std::string& path, const Profile& profile) {
    if (const std::string problem = profile.validate(); !problem.empty())
        throw config::ConfigError("profile not saved: " + problem);
    config::writeFileAtomically(path, profileToJson(profile));
}

vision::BallDetectorSettings loadBallSettings(const std::string& path) {
    const nlohmann::json json = config::readJsonFile(path);
    if (!json.is_object())
        throw config::ConfigError(path + ": ball settings must be a JSON object");
    const config::JsonFields root(json, path);
    root.requireSchemaVersion(Profile::kSchemaVersion);
    vision::BallDetectorSettings settings;
    ballFrom(root.object("ball"), &settings);
    root.rejectUnknownKeys();
    if (const std::string problem = settings.validate(); !problem.empty())
        throw config::ConfigError(path + ": " + problem);
    return settings;
}

void saveBallSettings(const std::string& path, const vision::BallDetectorSettings& settings) {
    if (const std::string problem = settings.validate(); !problem.empty())
        throw config::ConfigError("ball settings not saved: " + problem);
    const nlohmann::json j = {{"schema_version", Profile::kSchemaVersion},
                              {"ball", ballJson(settings)}};
    config::writeFileAtomically(path, j.dump(2) + "\n");
}

}  // namespace ballplate::pipeline
