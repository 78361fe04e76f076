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
    // For every top-view pixel, the camera pixel that sees that plate point (lens distortion
    // included), then one remap.
    cv::Mat mapX(kTopViewSidePx, kTopViewSidePx, CV_32F),
        mapY(kTopViewSidePx, kTopViewSidePx, CV_32F);
    std::vector<cv::Point3f> points;
    points.reserve(kTopViewSidePx * kTopViewSidePx);
    for (int v = 0; v < kTopViewSidePx; ++v) {
        for (int u = 0; u < kTopViewSidePx; ++u) {
            const cv::Point2d p = topViewToPlate({u + 0.5, v + 0.5});
            // Plate (+y up) → board (+y down on the print).
            points.emplace_back(static_cast<float>(p.x + board.plateCentreInBoardM.x),
                                static_cast<float>(board.plateCentreInBoardM.y - p.y), 0.0f);
        }
    }
    std::vector<cv::Point2f> pixels;
    cv::projectPoints(points, plate.rvec, plate.tvec, cv::Mat(camera.cameraMatrix),
                      cv::Mat(camera.distortion), pixels);
    for (int v = 0, i = 0; v < kTopViewSidePx; ++v) {
        for (int u = 0; u < kTopViewSidePx; ++u, ++i) {
            mapX.at<float>(v, u) = pixels[static_cast<std::size_t>(i)].x;
            mapY.at<float>(v, u) = pixels[static_cast<std::size_t>(i)].y;
        }
    }
    cv::Mat top;
    cv::remap(image, top, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    return top;
}

}  // namespace ballplate::vision
