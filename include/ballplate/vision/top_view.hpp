#pragma once

#include <opencv2/core.hpp>

#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/plate_board.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::vision {

/// The top view's scale: 2 px per mm, 600 × 600 px for the 30 cm plate (as the old program).
inline constexpr double kTopViewPxPerM = 2000.0;
inline constexpr int kTopViewSidePx = 600;

/// The perspective-corrected plate for display only (never in the control path): plate centre
/// at the middle, +x right, +y up, undistorted.
cv::Mat renderTopView(const cv::Mat& image, const PlateObservation& plate, const PlateBoard& board,
                      const CameraCalibration& camera);

/// Where a plate point (metres) lands in the top view.
cv::Point2d topViewPixel(const cv::Point2d& plateM);

/// The plate point (metres) a top-view pixel shows (for clicks that set the setpoint).
cv::Point2d topViewToPlate(const cv::Point2d& pixel);

}  // namespace ballplate::vision
