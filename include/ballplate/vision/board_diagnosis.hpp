#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/plate_board.hpp"

namespace ballplate::vision {

/// Why `board` is not found in `image` when the print and the board file may disagree: markers
/// of another dictionary, markers of none of the board's ids, or markers that fit a board of
/// another size. Slow (it tries every dictionary and size): for a run that never found the
/// board, not for the loop. Empty when the board is found as it is.
std::string diagnoseBoard(const cv::Mat& image, const PlateBoard& board,
                          const CameraCalibration& camera);

}  // namespace ballplate::vision
