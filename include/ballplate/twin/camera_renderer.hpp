#pragma once

#include <opencv2/core.hpp>

#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/level_reference.hpp"
#include "ballplate/vision/plate_board.hpp"

namespace ballplate::twin {

/// Where the camera is: a point X in the base frame is X_c = R·X + t in the camera's frame
/// (OpenCV convention: x right, y down, z along the view).
struct CameraPose {
    cv::Matx33d rotation = cv::Matx33d::eye();
    cv::Vec3d translation{0, 0, 0};

    /// A camera `heightM` above the plate centre looking straight down, its image x along the
    /// plate's +x and image y along the plate's −y (so the image shows the top view upright).
    static CameraPose lookingDown(double heightM, double plateCentreHeightM);
    /// The digital twin's camera (calib/twin_camera.yml): half a metre above the level plate,
    /// looking straight down.
    static CameraPose twinCamera(double plateNeutralHeightM);
};

/// The level reference of a camera at `pose`: the level plate as it sees it, exactly.
vision::LevelReference levelSeenFrom(const CameraPose& pose);

/// How the exposure differs from an ideal one.
struct ExposureOptions {
    double gain = 1.0;          ///< < 1 darker, > 1 over-exposed (values clip at 255)
    double noiseLevels = 0.0;   ///< sensor noise, standard deviation in 8-bit levels
    double motionBlurPx = 0.0;  ///< length of a horizontal motion smear
    unsigned seed = 1;          ///< same seed, same noise
};

/// Applies `options` to a rendered image (deterministic per seed).
cv::Mat expose(const cv::Mat& image, const ExposureOptions& options);

/// Draws what the camera sees: the printed plate under its pose, through a pinhole camera with
/// the calibration's lens distortion. Deterministic.
class CameraRenderer {
  public:
    CameraRenderer(const vision::CameraCalibration& camera, const CameraPose& pose,
                   const vision::PlateBoard& board);

    /// The camera image (8-bit BGR) of the plate at `plate`.
    cv::Mat render(const kinematics::PlatePose& plate) const;
    /// The same with the ball resting on the plate at plate point `ballM` (a shaded sphere of
    /// `radiusM`, ray-traced through the lens, so its outline is its true projection).
    cv::Mat render(const kinematics::PlatePose& plate, const cv::Point2d& ballM,
                   double radiusM) const;
    /// Where the light comes from (a direction in the base frame, toward the light).
    void setLight(const cv::Vec3d& towardLight) { light_ = cv::normalize(towardLight); }
    /// The homography from plate coordinates (metres, z = 0) to undistorted image pixels.
    cv::Matx33d plateToImage(const kinematics::PlatePose& plate) const;
    const vision::CameraCalibration& camera() const { return camera_; }
    const CameraPose& pose() const { return pose_; }

  private:
    vision::CameraCalibration camera_;
    CameraPose pose_;
    cv::Matx33d textureToPlate_;  // the sticker's pixels → plate metres
    cv::Mat texture_;             // the sticker, with the surround outside the plate disc
    cv::Mat mapX_, mapY_;         // distorted pixel → undistorted pixel
    cv::Vec3d light_{0.3 / 1.063, 0.2 / 1.063, 1.0 / 1.063};  // above, a little to the side
};

/// What `renderer` shows of one frame of a run (the ball only while it is on the plate).
cv::Mat renderFrame(const CameraRenderer& renderer, const CameraFrame& frame, double ballRadiusM);

}  // namespace ballplate::twin
