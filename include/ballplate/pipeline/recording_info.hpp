#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/loop_settings.hpp"
#include "ballplate/pipeline/loop_snapshot.hpp"

namespace ballplate::pipeline {

/// What a recording came from, written as JSON beside its CSV and video: the versions, the
/// rig file, the gains, the camera's calibration and level, the source and when.
struct RecordingInfo {
    static constexpr int kSchemaVersion = 1;
    std::string appVersion;
    std::string firmwareVersion;     ///< the firmware's banner; empty on the twin
    std::string startedAt;           ///< local time, ISO 8601 with its offset
    std::string stoppedAt;           ///< empty while recording
    unsigned long long rows = 0;     ///< CSV rows written (when stopped)
    unsigned long long dropped = 0;  ///< ticks the writer had to drop (when stopped)
    std::string sourceKind;          ///< "twin", "camera", "video" or "unknown"
    std::string sourceName;
    std::string rigFile;    ///< the rig file's path, empty when not known
    nlohmann::json rig;     ///< the rig as the loop used it (the rig file's JSON)
    std::string rigSha256;  ///< of rig.dump(): recomputable from the file
    control::ControllerGains gains;
    bool plannedMoves = true;
    bool learnLaps = false;
    double tiltLimitRad = 0.0;
    std::optional<vision::CameraCalibration> calibration;
    std::optional<vision::LevelReference> levelReference;
    std::string csvFile;    ///< file names beside this file
    std::string videoFile;  ///< empty without video
};

/// The info for a recording starting now on `rig` (read from `rigFile`, if known) with
/// `settings`, and what the loop's latest snapshot says of the source, camera and firmware.
RecordingInfo recordingInfoNow(const config::RigConfig& rig, const std::string& rigFile,
                               const LoopSettings& settings, const LoopSnapshot* latest);

/// Where the info of the recording whose CSV or video is `path` goes: beside it, as .json.
std::string recordingInfoPath(const std::string& path);
/// Writes `info` to `path` atomically; throws config::ConfigError.
void saveRecordingInfo(const std::string& path, const RecordingInfo& info);
/// Reads an info file; throws config::ConfigError naming the file and the field.
RecordingInfo loadRecordingInfo(const std::string& path);
/// The info beside the recording `path` (a CSV, a video), none if there is no such file;
/// throws config::ConfigError if there is one and it is malformed.
std::optional<RecordingInfo> recordingInfoBeside(const std::string& path);
/// A few lines for people: when, what source, which rig, gains, calibration and level.
std::string describeRecording(const RecordingInfo& info);

/// The local time now, ISO 8601 with its UTC offset ("2026-12-18T05:30:01+0100").
std::string localTimeNowIso();

}  // namespace ballplate::pipeline
