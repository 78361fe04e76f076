#include "ballplate/twin/scenario_camera.hpp"

namespace ballplate::twin {

ScenarioCamera::ScenarioCamera(const config::RigConfig& rig, const Scenario& scenario,
                               const vision::CameraCalibration& calibration,
                               const vision::PlateBoard& board)
    : run_(runClosedLoop(rig, scenario, control::defaultControllerGains())),
      renderer_(calibration, CameraPose::twinCamera(rig.geometry.neutralHeightM), board),
      frames_(cameraFrames(run_, scenario.twin.cameraFps)),
      ballRadiusM_(rig.ballRadiusM),
      fps_(scenario.twin.cameraFps) {}

bool ScenarioCamera::next(cv::Mat* frame) {
    if (index_ >= frames_.size())
        return false;
    *frame = renderFrame(renderer_, frames_[index_++], ballRadiusM_);
    return true;
}

}  // namespace ballplate::twin
