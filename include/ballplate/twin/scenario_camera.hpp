#pragma once

#include <memory>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/scenario.hpp"
#include "ballplate/vision/frame_reader.hpp"

namespace ballplate::twin {

/// The twin's rendered camera watching a scenario run on `rig`: frames like a camera's, each
/// rendered when asked for (a whole run rendered up front would hold hundreds of megabytes).
class ScenarioCamera : public vision::FrameReader {
  public:
    /// Runs `scenario` on the twin of `rig` with the default gains, seen by a camera with
    /// `calibration` looking at `board`; throws config::ConfigError if the scenario does not fit.
    ScenarioCamera(const config::RigConfig& rig, const Scenario& scenario,
                   const vision::CameraCalibration& calibration, const vision::PlateBoard& board);
    ScenarioCamera(const ScenarioCamera&) = delete;  // its frames point into its run
    ScenarioCamera& operator=(const ScenarioCamera&) = delete;

    bool next(cv::Mat* frame) override;
    cv::Size obtainedSize() const override { return renderer_.camera().imageSize; }
    double obtainedFps() const override { return fps_; }

  private:
    SimRun run_;
    CameraRenderer renderer_;
    std::vector<CameraFrame> frames_;
    double ballRadiusM_;
    double fps_;
    std::size_t index_ = 0;
};

}  // namespace ballplate::twin
