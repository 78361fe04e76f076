#pragma once

#include <cstdint>
#include <optional>

#include "ballplate/control/setpoint.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/twin/digital_twin.hpp"
#include "ballplate/vision/frame_tracker.hpp"

namespace ballplate::twin {

/// The camera as the real pipeline sees it: each exposure renders the twin's plate and ball and
/// runs the plate and ball detectors on the image. Replaces the simple sensor model.
class RenderedEye {
  public:
    /// The twin's camera (calib/twin_camera.yml) above the plate of calib/plate_board.json;
    /// each frame gets `imageNoiseLevels` of sensor noise (1σ, 8-bit levels), drawn from `seed`.
    RenderedEye(const vision::PlateBoard& board, const vision::CameraCalibration& camera,
                double plateNeutralHeightM, double ballRadiusM, double imageNoiseLevels,
                std::uint64_t seed);

    /// What the camera makes of the twin's state now (timeS is left for the caller).
    control::BallMeasurement look(const DigitalTwin& twin);

  private:
    CameraRenderer renderer_;
    vision::FrameTracker eye_;
    vision::LevelReference level_;
    double ballRadiusM_;
    double imageNoiseLevels_;
    std::uint64_t seed_;
    std::uint64_t frameIndex_ = 0;
};

}  // namespace ballplate::twin
