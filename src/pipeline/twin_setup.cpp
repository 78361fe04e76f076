#include "ballplate/pipeline/twin_setup.hpp"

#include "ballplate/config/data_paths.hpp"

namespace ballplate::pipeline {

TwinAssets loadTwinAssets() {
    return {vision::loadPlateBoard(config::findDataFile("calib/plate_board.json")),
            vision::loadCameraCalibration(config::findDataFile("calib/twin_camera.yml")),
            twin::TwinParams{}};
}

std::unique_ptr<TwinFeed> makeTwinFeed(const config::RigConfig& rig, const TwinAssets& assets,
                                       double speed) {
    auto feed = std::make_unique<TwinFeed>(rig, assets.twin, assets.board, assets.camera, speed);
    feed->placeBall(0.06, -0.04);
    return feed;
}

}  // namespace ballplate::pipeline
