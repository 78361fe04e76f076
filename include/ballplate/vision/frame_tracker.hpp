#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "ballplate/vision/ball_detector.hpp"
#include "ballplate/vision/plate_detector.hpp"
#include "ballplate/vision/plate_tracker.hpp"

namespace ballplate::vision {

/// The plate as one frame of a stream gave it.
struct PlateInFrame {
    PlateObservation seen;    ///< this frame's own detection
    TrackedPlate tracked;     ///< after the plausibility gate
    PlateObservation usable;  ///< the pose to place the ball with; found = tracked.usable()
    std::string problem;      ///< why there is no usable plate, or why this frame's was refused
};

/// Plate, then ball, frame after frame: the plate's corners are tracked from the last fresh
/// pose and gated by a PlateTracker, and the ball is looked for near where it last was. The
/// live loop and the twin's rendered eye both see through this.
class FrameTracker {
  public:
    FrameTracker(const PlateBoard& board, const CameraCalibration& camera,
                 const BallDetectorSettings& ball);

    /// The plate in `image`, exposed at `timeS`.
    PlateInFrame plate(const cv::Mat& image, double timeS);
    /// The ball in the same image, placed on `plate` (plate().usable).
    BallObservation ball(const cv::Mat& image, const PlateObservation& plate);
    /// The ball's colour mask of `image`, for display.
    cv::Mat ballMask(const cv::Mat& image) const { return balls_.mask(image); }

    /// Looks for the ball with new settings from the next frame on.
    void setBallSettings(const BallDetectorSettings& ball);
    /// Uses another lens model, and forgets the plate and ball seen through the old one.
    void setCamera(const CameraCalibration& camera);
    /// Forgets the plate and the ball (a new camera, a new scene).
    void reset();
    /// The camera's corner noise as a still plate showed it (px RMS fit): poses are then held
    /// to its fit (reprojectionLimitPx) rather than to the calibration's, until the camera
    /// changes.
    void setCornerNoisePx(double noisePx) { plates_.setCornerNoisePx(noisePx); }
    /// The largest RMS fit a pose may have now.
    double poseFitLimitPx() const { return plates_.maxReprojectionPx(); }
    /// The board normal (camera frame) of the level plate, if known: with no recent pose it
    /// decides between the two planar solutions of a fresh search.
    void setLevelNormal(const std::optional<cv::Vec3d>& normalInCamera) {
        levelNormal_ = normalInCamera;
    }

  private:
    PlateBoard board_;
    CameraCalibration camera_;
    BallDetectorSettings ballSettings_;
    PlateDetector plates_;
    BallDetector balls_;
    PlateTracker tracker_;
    PlateObservation lastFresh_;           // what the fast path tracks from
    std::optional<cv::Vec3d> lastNormal_;  // of the last fresh pose, kept across a loss
    std::optional<cv::Vec3d> levelNormal_;
    std::optional<cv::Vec3d> lastBall_;  // centre and radius, px
};

}  // namespace ballplate::vision
