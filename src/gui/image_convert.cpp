#include "image_convert.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace ballplate::gui {

QImage toQImage(const cv::Mat& image) {
    if (image.empty())
        return {};
    if (image.type() == CV_8UC1) {
        return QImage(image.data, image.cols, image.rows, static_cast<int>(image.step),
                      QImage::Format_Grayscale8)
            .copy();
    }
    if (image.type() == CV_8UC3) {
        return QImage(image.data, image.cols, image.rows, static_cast<int>(image.step),
                      QImage::Format_BGR888)
            .copy();
    }
    return {};
}

QImage toQImage(const cv::Mat& image, const QSize& fit) {
    if (image.empty() || fit.isEmpty())
        return toQImage(image);
    const double scale =
        std::min({1.0, fit.width() / double(image.cols), fit.height() / double(image.rows)});
    if (scale >= 1.0)
        return toQImage(image);
    cv::Mat small;
    cv::resize(image, small, cv::Size(), scale, scale, cv::INTER_AREA);
    return toQImage(small);
}

}  // namespace ballplate::gui
