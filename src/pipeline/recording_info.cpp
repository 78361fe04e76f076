#include "ballplate/pipeline/recording_info.hpp"

#include <cstdio>
#include <ctime>
#include <filesystem>

#include "ballplate/common/sha256.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/common/version.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/settings_json.hpp"

namespace ballplate::pipeline {
namespace {

std::string fixed(double value, int decimals) {
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
    return text;
}

}  // namespace

std::string localTimeNowIso() {
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    char text[40];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S%z", &local);
    return text;
}

RecordingInfo recordingInfoNow(const config::RigConfig& rig, const std::string& rigFile,
                               const LoopSettings& settings, const LoopSnapshot* latest) {
    RecordingInfo info;
    info.appVersion = common::appVersion();
    info.startedAt = localTimeNowIso();
    info.rigFile = rigFile;
    info.rig = config::rigConfigJson(rig);
    info.rigSha256 = common::sha256Hex(info.rig.dump());
    info.gains = settings.gains;
    info.plannedMoves = settings.plannedMoves;
    info.learnLaps = settings.learnLaps;
    info.tiltLimitRad = settings.tiltLimitRad;
    info.sourceKind = "unknown";  // until the loop has shown a frame
    if (latest) {
        info.sourceKind = feedKindName(latest->feedKind);
        info.sourceName = latest->source;
        if (latest->rigKind == rig::RigKind::Serial)
            info.firmwareVersion = latest->link.firmwareVersion;
        if (latest->camera)
            info.calibration = *latest->camera;
        info.levelReference = latest->levelReference;
    }
    return info;
}

std::string recordingInfoPath(const std::string& path) {
    return std::filesystem::path(path).replace_extension(".json").string();
}

void saveRecordingInfo(const std::string& path, const RecordingInfo& info) {
    nlohmann::json j = {
        {"schema_version", RecordingInfo::kSchemaVersion},
        {"app_version", info.appVersion},
        {"firmware_version", info.firmwareVersion},
        {"started", info.startedAt},
        {"stopped", info.stoppedAt},
        {"rows", info.rows},
        {"dropped", info.dropped},
        {"source", {{"kind", info.sourceKind}, {"name", info.sourceName}}},
        {"rig", {{"file", info.rigFile}, {"sha256", info.rigSha256}, {"content", info.rig}}},
        {"gains", gainsJson(info.gains)},
        {"planned_moves", info.plannedMoves},
        {"learn_laps", info.learnLaps},
        {"tilt_limit_deg", radToDeg(info.tiltLimitRad)},
        {"files", {{"csv", info.csvFile}, {"video", info.videoFile}}}};
    if (info.calibration)
        j["calibration"] = calibrationJson(*info.calibration);
    if (info.levelReference)
        j["level_reference"] = levelReferenceJson(*info.levelReference);
    config::writeFileAtomically(path, j.dump(2) + "\n");
}

RecordingInfo loadRecordingInfo(const std::string& path) {
    const nlohmann::json json = config::readJsonFile(path);
    if (!json.is_object())
        throw config::ConfigError(path + ": a recording's info must be a JSON object");
    const config::JsonFields root(json, path);
    root.requireSchemaVersion(RecordingInfo::kSchemaVersion);
    RecordingInfo info;
    info.appVersion = root.text("app_version");
    info.firmwareVersion = root.textOr("firmware_version", "");
    info.startedAt = root.text("started");
    info.stoppedAt = root.textOr("stopped", "");
    info.rows = static_cast<unsigned long long>(root.numberInOr("rows", 0, 0, 1e15, "rows"));
    info.dropped = static_cast<unsigned long long>(root.numberInOr("dropped", 0, 0, 1e15, "ticks"));
    {
        const auto source = root.object("source");
        info.sourceKind = source.text("kind");
        if (info.sourceKind != "twin" && info.sourceKind != "camera" &&
            info.sourceKind != "video" && info.sourceKind != "unknown")
            source.fail("kind", "must be twin, camera, video or unknown");
        info.sourceName = source.textOr("name", "");
        source.rejectUnknownKeys();
    }
    {
        const auto rig = root.object("rig");
        info.rigFile = rig.textOr("file", "");
        info.rigSha256 = rig.text("sha256");
        info.rig = rig.object("content").raw();
        config::parseRigConfig(info.rig, path + ": rig.content");  // a rig one can load
        if (common::sha256Hex(info.rig.dump()) != info.rigSha256)
            rig.fail("sha256", "does not match the rig's content (the file was edited)");
        rig.rejectUnknownKeys();
    }
    info.gains = gainsFrom(root.object("gains"));
    info.plannedMoves = root.booleanOr("planned_moves", true);
    info.learnLaps = root.booleanOr("learn_laps", false);
    info.tiltLimitRad = degToRad(root.numberInOr("tilt_limit_deg", 20.0, 0.1, 45.0, "deg"));
    if (root.has("calibration"))
        info.calibration = calibrationFrom(root.object("calibration"));
    if (root.has("level_reference"))
        info.levelReference = levelReferenceFrom(root.object("level_reference"));
    {
        const auto files = root.object("files");
        info.csvFile = files.textOr("csv", "");
        info.videoFile = files.textOr("video", "");
        files.rejectUnknownKeys();
    }
    root.rejectUnknownKeys();
    return info;
}

std::optional<RecordingInfo> recordingInfoBeside(const std::string& path) {
    const std::string infoPath = recordingInfoPath(path);
    if (infoPath == path || !std::filesystem::is_regular_file(infoPath))
        return std::nullopt;
    return loadRecordingInfo(infoPath);
}

std::string describeRecording(const RecordingInfo& info) {
    std::string text = "recorded " + info.startedAt;
    if (!info.stoppedAt.empty())
        text += " to " + info.stoppedAt + " (" + std::to_string(info.rows) + " rows)";
    text += " by ballplate " + info.appVersion + " from the " + info.sourceKind;
    if (!info.sourceName.empty())
        text += " (" + info.sourceName + ")";
    text += "\nrig " + (info.rigFile.empty() ? std::string("(file not known)") : info.rigFile) +
            ", sha256 " + info.rigSha256.substr(0, 12) + "…";
    if (!info.firmwareVersion.empty())
        text += ", firmware " + info.firmwareVersion;
    text += "\ngains x Kp " + fixed(info.gains.x.kpDegPerCm(), 3) + " Ki " +
            fixed(info.gains.x.kiDegPerCmS(), 3) + " Kd " + fixed(info.gains.x.kdDegSPerCm(), 3) +
            ", y Kp " + fixed(info.gains.y.kpDegPerCm(), 3) + " Ki " +
            fixed(info.gains.y.kiDegPerCmS(), 3) + " Kd " + fixed(info.gains.y.kdDegSPerCm(), 3) +
            ", delay " + fixed(1000.0 * info.gains.estimator.actuationDelayS, 0) + " ms, " +
            (info.plannedMoves ? "planned moves" : "plain steps") +
            (info.learnLaps ? ", paths learnt lap by lap" : "") + ", limit " +
            fixed(radToDeg(info.tiltLimitRad), 1) + "°";
    if (info.calibration) {
        const auto& c = *info.calibration;
        text += "\ncalibration " + (c.file.empty() ? std::string("(made in the window)") : c.file) +
                ", " + std::to_string(c.imageSize.width) + "×" +
                std::to_string(c.imageSize.height) + ", " +
                (c.reprojectionErrorPx ? fixed(*c.reprojectionErrorPx, 2) + " px"
                                       : std::string("residual not known"));
    }
    text += info.levelReference ? "; level reference " + (info.levelReference->date.empty()
                                                              ? std::string("kept")
                                                              : info.levelReference->date)
                                : std::string("; no level reference");
    return text;
}

}  // namespace ballplate::pipeline
