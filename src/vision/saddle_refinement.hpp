#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace ballplate::vision::detail {

/// The half-width (px) of the window that refines a ChArUco saddle whose markers' corners lie
/// `marginPx` from it along each axis (the white margin between a marker and its square).
int saddleWindowRadius(double marginPx);

/// Refines chessboard saddles in `gray` to sub-pixel accuracy, in place, in a window that keeps
/// the markers' corners out, with a tight convergence test.
void refineSaddles(const cv::Mat& gray, std::vector<cv::Point2f>& corners, double marginPx);

}  // namespace ballplate::vision::detail
