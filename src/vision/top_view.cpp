#include "ballplate/vision/top_view.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace ballplate::vision {

cv::Point2d topViewPixel(const cv::Point2d& plateM) {
    return {kTopViewSidePx / 2.0 + plateM.x * kTopViewPxPerM,
            kTopViewSidePx / 2.0 - plateM.y * kTopViewPxPerM};
}

cv::Point2d topViewToPlate(const cv::Point2d& pixel) {
    return {(pixel.x - kTopViewSidePx / 2.0) / kTopViewPxPerM,
            (kTopViewSidePx / 2.0 - pixel.y) / kTopViewPxPerM};
}

cv::Mat renderTopView(const cv::Mat& image, const PlateObservation& plate, const PlateBoard& board,
                      const CameraCalibration& camera) {
    if (!plate.found)
        return cv::Mat(kTopViewSidePx, kTopViewSidePx, image.type(), cv::Scalar::all(0));
    // The camera pixel that sees each plate point (lens distortion included), projected on a
    // grid every kGridPx and interpolated in between: the lens mapping is smooth, and this keeps
    // a 25 Hz display repaint cheap (projecting all 360,000 pixels took most of a core).
    constexpr int kGridPx = 10;
    constexpr int kGrid = kTopViewSidePx / kGridPx + 1;
    std::vector<cv::Point3f> points;
    points.reserve(kGrid * kGrid);
    for (int j = 0; j < kGrid; ++j) {
        for (int i = 0; i < kGrid; ++i) {
            const cv::Point2d p = topViewToPlate({i * kGridPx + 0.5, j * kGridPx + 0.5});
            // Plate (+y up) → board (+y down on the print).
            points.emplace_back(static_cast<float>(p.x + board.plateCentreInBoardM.x),
                                static_cast<float>(board.plateCentreInBoardM.y - p.y), 0.0f);
        }
    }
    std::vector<cv::Point2f> pixels;
    cv::projectPoints(points, plate.rvec, plate.tvec, cv::Mat(camera.cameraMatrix),
                      cv::Mat(camera.distortion), pixels);
    cv::Mat gridX(kGrid, kGrid, CV_32F), gridY(kGrid, kGrid, CV_32F);
    for (int j = 0, k = 0; j < kGrid; ++j) {
        for (int i = 0; i < kGrid; ++i, ++k) {
            gridX.at<float>(j, i) = pixels[static_cast<std::size_t>(k)].x;
            gridY.at<float>(j, i) = pixels[static_cast<std::size_t>(k)].y;
        }
    }
    // Bilinear between the four nodes around each pixel (node n is pixel n·kGridPx).
    cv::Mat mapX(kTopViewSidePx, kTopViewSidePx, CV_32F),
        mapY(kTopViewSidePx, kTopViewSidePx, CV_32F);
    for (int v = 0; v < kTopViewSidePx; ++v) {
        const int j = v / kGridPx;
        const float fy = static_cast<float>(v % kGridPx) / kGridPx;
        for (int u = 0; u < kTopViewSidePx; ++u) {
            const int i = u / kGridPx;
            const float fx = static_cast<float>(u % kGridPx) / kGridPx;
            auto blend = [&](const cv::Mat& g) {
                const float top = g.at<float>(j, i) * (1 - fx) + g.at<float>(j, i + 1) * fx;
                const float bottom =
                    g.at<float>(j + 1, i) * (1 - fx) + g.at<float>(j + 1, i + 1) * fx;
                return top * (1 - fy) + bottom * fy;
            };
            mapX.at<float>(v, u) = blend(gridX);
            mapY.at<float>(v, u) = blend(gridY);
        }
    }
    cv::Mat top;
    cv::remap(image, top, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    return top;
}

}  // namespace ballplate::vision
