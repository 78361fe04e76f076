#pragma once

#include <QImage>
#include <opencv2/core.hpp>

namespace ballplate::gui {

/// An 8-bit BGR or gray OpenCV image as a QImage that owns its pixels.
QImage toQImage(const cv::Mat& image);

}  // namespace ballplate::gui
