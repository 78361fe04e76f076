#pragma once

#include <opencv2/core.hpp>

namespace ballplate::vision::detail {

/// How much of a corner there is at `at` in `gray`: the smaller eigenvalue of the structure
/// tensor (mean of ∇I·∇Iᵀ, grey levels² per px²) over a (2·radius+1)² window. A chessboard
/// saddle has strong gradients both ways; a flat patch or a single edge has next to none.
double cornerStrength(const cv::Mat& gray, const cv::Point2f& at, int radius = 4);

}  // namespace ballplate::vision::detail
