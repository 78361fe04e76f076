#include "image_convert.hpp"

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

}  // namespace ballplate::gui
