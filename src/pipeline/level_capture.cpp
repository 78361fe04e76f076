#include "ballplate/pipeline/level_capture.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ballplate/common/units.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::pipeline {

void LevelCapture::use(const std::optional<vision::LevelReference>& level) {
    reference_ = level;
    wanted_ = 0;
    poses_.clear();
}

void LevelCapture::drop(std::string why) {
    wanted_ = 0;
    poses_.clear();
    problem_ = std::move(why);
}

bool LevelCapture::start(const vision::PlateObservation& plate, const kinematics::Tilt& commandTilt,
                         const kinematics::Tilt& sentTilt, int frames) {
    if (!plate.found)
        throw std::runtime_error("no plate in sight to take as level");
    if (plate.fromMarkers)
        throw std::runtime_error(
            "too little of the board in sight to take as level (a pose from the markers alone "
            "is degrees off in tilt): uncover the plate");
    // The plate is only level where it is commanded level: taken elsewhere, every later tilt
    // would read off by the commanded one.
    constexpr double kLevelToleranceRad = 1e-4;  // 0.006°: Level and Manual at 0° ask for 0
    if (std::hypot(commandTilt.alphaRad, commandTilt.betaRad) > kLevelToleranceRad) {
        char tilt[96];
        std::snprintf(tilt, sizeof tilt, "α %.2f°, β %.2f°", radToDeg(commandTilt.alphaRad),
                      radToDeg(commandTilt.betaRad));
        drop(std::string("the level was not taken: the plate is commanded to ") + tilt +
             ", not level; choose Level (or Manual at 0°) first");
        return false;
    }
    problem_.clear();
    if (frames <= 1) {
        reference_ = vision::LevelReference::capture(plate);
        return true;
    }
    poses_ = {plate};
    wanted_ = frames;
    heldTilt_ = sentTilt;
    return false;
}

bool LevelCapture::observe(const vision::PlateObservation& plate, const kinematics::Tilt& sentTilt,
                           LoopMode mode, LoopSnapshot* s) {
    bool changed = false;
    // The frame was exposed under the previous command: it must be the one the capture began
    // under, or the plate was moving.
    const bool moved = std::abs(sentTilt.alphaRad - heldTilt_.alphaRad) > 1e-9 ||
                       std::abs(sentTilt.betaRad - heldTilt_.betaRad) > 1e-9;
    if (wanted_ > 0 && (moved || mode == LoopMode::Balance))
        drop("the level was not taken: the plate moved before enough frames were seen");
    if (wanted_ > 0 && plate.found && !plate.fromMarkers)
        poses_.push_back(plate);
    if (wanted_ > 0 && static_cast<int>(poses_.size()) >= wanted_) {
        reference_ = vision::LevelReference::average(poses_);
        stillFitPx_ = vision::cornerNoisePx(poses_);
        wanted_ = 0;
        poses_.clear();
        changed = true;
    }
    s->levelCaptureFrames = static_cast<int>(poses_.size());
    s->levelCaptureProblem = problem_;
    if (reference_)
        s->levelReference = reference_;
    return changed;
}

}  // namespace ballplate::pipeline
