#pragma once

#include <optional>
#include <string>

#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/pipeline/loop_settings.hpp"
#include "ballplate/vision/level_reference.hpp"

namespace ballplate::pipeline {

/// Which camera the operator chose.
struct CameraChoice {
    FeedKind source = FeedKind::Twin;  ///< "twin", "camera" or "video" in a profile
    int index = 0;                     ///< camera index
    int width = 640, height = 480;
    double fps = 30.0;
    std::string videoPath;
};

/// An operator's saved setup: ball detection, gains, limits, trims, camera and calibration.
struct Profile {
    static constexpr int kSchemaVersion = 1;
    LoopSettings settings;
    CameraChoice camera;
    std::string calibrationFile;  ///< empty: the shipped one for the chosen camera
    /// The plate's level as this camera sees it (a camera's, never the twin's).
    std::optional<vision::LevelReference> levelReference;

    /// Empty when usable, otherwise the first problem.
    std::string validate() const;
};

/// The profile as JSON text (operator units: degrees, cm).
std::string profileToJson(const Profile& profile);
/// Reads a profile; throws config::ConfigError naming the file and the field when it is
/// malformed, of another schema version, or out of range.
Profile loadProfile(const std::string& path);
/// Writes a profile atomically (a crash leaves the old file or the new one, never half).
void saveProfile(const std::string& path, const Profile& profile);

/// The ball-detection part alone (the detection panel's save and load), same checks.
vision::BallDetectorSettings loadBallSettings(const std::string& path);
/// Writes the ball-detection settings atomically; throws config::ConfigError if invalid.
void saveBallSettings(const std::string& path, const vision::BallDetectorSettings& settings);

}  // namespace ballplate::pipeline
