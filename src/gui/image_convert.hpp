#pragma once

#include <QImage>
#include <opencv2/core.hpp>

namespace ballplate::gui {

/// An 8-bit BGR or gray OpenCV image as a QImage that owns its pixels.
QImage toQImage(const cv::Mat& image);
/// The same, first shrunk (area averaging) to fit `fit` if it is larger: a display never needs
/// more pixels than it has, and shrinking in OpenCV is far cheaper than a smooth paint.
QImage toQImage(const cv::Mat& image, const QSize& fit);

}  // namespace ballplate::gui
