#pragma once

#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/control_loop.hpp"
#include "ballplate/pipeline/twin_setup.hpp"

namespace ballplate::pipeline::testing_support {

inline config::RigConfig shippedRig() {
    return config::loadRigConfig(ballplate::testing::sourcePath("calib/rig.json"));
}

inline TwinAssets shippedAssets() {
    return {vision::loadPlateBoard(ballplate::testing::sourcePath("calib/plate_board.json")),
            vision::loadCameraCalibration(ballplate::testing::sourcePath("calib/twin_camera.yml")),
            twin::TwinParams{}};
}

/// A loop on the twin's rendered camera, free-running (twin time is not tied to the wall).
inline std::unique_ptr<ControlLoop> twinLoop() {
    const auto rig = shippedRig();
    const auto assets = shippedAssets();
    return std::make_unique<ControlLoop>(rig, assets.board, assets.camera,
                                         makeTwinFeed(rig, assets, 0.0));
}

/// Runs `ticks` ticks with `settings`; returns the last snapshot.
inline LoopSnapshot runTicks(ControlLoop& loop, const LoopSettings& settings, int ticks) {
    LoopSnapshot last;
    for (int i = 0; i < ticks; ++i)
        last = loop.tick(settings).value();
    return last;
}

/// A fresh `folder` holding `frames` of the twin's camera (f000.png, …), a recording for feeds
/// that end.
inline void writeTwinFrames(const std::filesystem::path& folder, int frames) {
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder);
    auto source = twinLoop();
    for (int i = 0; i < frames; ++i) {
        const auto s = source->tick(LoopSettings{}).value();
        cv::imwrite((folder / cv::format("f%03d.png", i)).string(), s.frame);
    }
}

inline double tiltDeg(const kinematics::Tilt& t) {
    return radToDeg(std::hypot(t.alphaRad, t.betaRad));
}

}  // namespace ballplate::pipeline::testing_support
