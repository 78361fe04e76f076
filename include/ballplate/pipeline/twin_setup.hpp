#pragma once

#include <memory>
#include <string>

#include "ballplate/pipeline/twin_feed.hpp"
#include "ballplate/twin/twin_params.hpp"
#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/plate_board.hpp"

namespace ballplate::pipeline {

/// The shipped plate board and the twin camera's calibration, and the twin's physical
/// parameters (its defaults, or a twin parameter file's, e.g. one commissioning wrote).
struct TwinAssets {
    vision::PlateBoard board;
    vision::CameraCalibration camera;
    twin::TwinParams twin;
};

/// calib/plate_board.json and calib/twin_camera.yml, found by config::findDataFile; throws
/// config::ConfigError.
TwinAssets loadTwinAssets();

/// The twin as a live feed with the assets' parameters, the ball dropped off-centre so there is
/// something to balance.
std::unique_ptr<TwinFeed> makeTwinFeed(const config::RigConfig& rig, const TwinAssets& assets,
                                       double speed = 1.0);

}  // namespace ballplate::pipeline
