#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/plate_board.hpp"

namespace ballplate::vision {

/// When a view of the board is worth keeping.
struct CaptureRules {
    int minCorners = 8;          ///< fewer say little about the lens
    double maxTiltDeg = 60.0;    ///< steeper views detect corners poorly
    double stillPx = 1.5;        ///< corners may move at most this much between frames …
    int stillFrames = 3;         ///< … over this many frames for an automatic capture
    double minNoveltyPx = 40.0;  ///< mean corner distance from every kept view
};

/// Why a frame was or was not kept.
enum class CaptureVerdict { Kept, NoBoard, TooFewCorners, TooTilted, NotStill, TooSimilar };

/// One kept view and, after calibrate(), its reprojection error.
struct CalibrationView {
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    double errorPx = 0.0;
};

/// A camera calibration in progress, Qt-free so the GUI wizard only drives it: offer frames
/// (kept automatically when the board is still and shows something new), or add them by hand,
/// calibrate after each capture, inspect per-view errors, drop the worst view.
class CalibrationSession {
  public:
    CalibrationSession(const PlateBoard& board, const cv::Size& imageSize,
                       const CaptureRules& rules = {});

    /// A live frame: kept once the board has been still for rules.stillFrames and is new.
    CaptureVerdict offer(const cv::Mat& frame);
    /// A frame the operator chose: kept if it passes every rule but stillness.
    CaptureVerdict add(const cv::Mat& frame);

    /// Calibrates from the kept views (at least 4); fills each view's error. Nothing if too few.
    std::optional<CameraCalibration> calibrate();
    /// The view with the largest error after calibrate() (none before).
    std::optional<std::size_t> worstView() const;
    /// Removes view `index`.
    void removeView(std::size_t index);

    const std::vector<CalibrationView>& views() const { return views_; }
    /// Corners kept per cell of a 8 × 6 grid over the image: where the lens is still unseen.
    cv::Mat coverage() const;

  private:
    CaptureVerdict judge(const cv::Mat& frame, CalibrationView* view, double* tiltDeg) const;
    bool novel(const CalibrationView& view) const;

    PlateBoard board_;
    cv::Size imageSize_;
    CaptureRules rules_;
    cv::Ptr<cv::aruco::CharucoBoard> charuco_;
    std::vector<CalibrationView> views_;
    std::optional<CalibrationView> previous_;
    int stillCount_ = 0;
    bool calibrated_ = false;
};

}  // namespace ballplate::vision
