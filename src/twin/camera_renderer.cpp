#include "ballplate/twin/camera_renderer.hpp"

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace ballplate::twin {
namespace {

// 5 px/mm: over twice the finest camera scale at half a metre, so the bilinear warp neither
// aliases nor blurs more than a real lens there, and the shipped board's squares and markers
// are whole texels. The texture is pre-smoothed to match the camera.
constexpr int kTextureDpi = 127;
constexpr int kTextureSupersampling = 4;
constexpr double kUsualPlateHeightM = 0.10;  // the plate centre above the base, at rest
const cv::Scalar kSurround(55, 55, 55);      // the dark table around the plate

cv::Mat pixelGridToUndistorted(const vision::CameraCalibration& camera, cv::Mat* mapY) {
    const cv::Size size = camera.imageSize;
    std::vector<cv::Point2f> pixels;
    pixels.reserve(static_cast<std::size_t>(size.area()));
    for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x)
            pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
    }
    std::vector<cv::Point2f> ideal;
    const cv::Mat k(camera.cameraMatrix);
    cv::undistortPoints(pixels, ideal, k, cv::Mat(camera.distortion), cv::noArray(), k);
    cv::Mat mapX(size, CV_32F);
    *mapY = cv::Mat(size, CV_32F);
    for (int y = 0, i = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x, ++i) {
            mapX.at<float>(y, x) = ideal[static_cast<std::size_t>(i)].x;
            mapY->at<float>(y, x) = ideal[static_cast<std::size_t>(i)].y;
        }
    }
    return mapX;
}

}  // namespace

vision::LevelReference levelSeenFrom(const CameraPose& pose) {
    // Board axes in the level plate's frame: x along +x, y down the print (−y), z into it (−z);
    // the level plate's frame is the base frame, which the camera pose maps into the camera.
    const cv::Matx33d boardToPlate(1, 0, 0, 0, -1, 0, 0, 0, -1);
    vision::LevelReference reference;
    reference.boardToCamera = pose.rotation * boardToPlate;
    reference.date = "digital twin";
    return reference;
}

CameraPose CameraPose::twinCamera(double plateNeutralHeightM) {
    return lookingDown(0.5, plateNeutralHeightM);
}

CameraPose CameraPose::lookingDown(double heightM, double plateCentreHeightM) {
    CameraPose pose;
    // Camera axes in the base frame: x_c = +x, y_c = −y, z_c = −z (looking down).
    pose.rotation = cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1);
    const cv::Vec3d position(0, 0, plateCentreHeightM + heightM);
    pose.translation = -(pose.rotation * position);
    return pose;
}

CameraRenderer::CameraRenderer(const vision::CameraCalibration& camera, const CameraPose& pose,
                               const vision::PlateBoard& board)
    : camera_(camera), pose_(pose) {
    // OpenCV draws a board's markers half a pixel off its squares (it maps their corners to
    // pixel centres, the squares to pixel edges): drawn at four times the texture's scale and
    // averaged down, they sit within an eighth of a texel, as on a print.
    const vision::PlateSticker fine =
        vision::renderPlateStickerMapped(board, kTextureSupersampling * kTextureDpi);
    cv::Mat gray;
    cv::resize(
        fine.image, gray,
        cv::Size(fine.image.cols / kTextureSupersampling, fine.image.rows / kTextureSupersampling),
        0, 0, cv::INTER_AREA);
    // Texel u averages fine pixels k·u to k·u + k − 1, so its centre is fine pixel k·u + (k − 1)/2.
    const double k = kTextureSupersampling;
    textureToPlate_ =
        fine.pixelToPlateM * cv::Matx33d(k, 0, 0.5 * (k - 1), 0, k, 0.5 * (k - 1), 0, 0, 1);
    // A camera pixel averages the print over its area; the warp samples the texture at points.
    // Smoothed to a pixel's width (σ 0.3 of it) where the plate usually is, a far camera sees
    // the print as a sensor would, not aliased (at half a metre the 0.7 texels stand).
    const cv::Vec3d plateCentre =
        pose_.rotation * cv::Vec3d(0, 0, kUsualPlateHeightM) + pose_.translation;
    const double texelsPerPixel =
        plateCentre[2] / (textureToPlate_(0, 0) * camera_.cameraMatrix(0, 0));
    cv::GaussianBlur(gray, gray, cv::Size(0, 0), std::max(0.7, 0.3 * texelsPerPixel));
    cv::cvtColor(gray, texture_, cv::COLOR_GRAY2BGR);
    cv::Mat outside(texture_.size(), CV_8U, cv::Scalar(255));
    cv::circle(outside, {texture_.cols / 2, texture_.rows / 2}, texture_.cols / 2, cv::Scalar(0),
               -1, cv::LINE_AA);
    texture_.setTo(kSurround, outside);
    mapX_ = pixelGridToUndistorted(camera_, &mapY_);
}

cv::Matx33d CameraRenderer::plateToImage(const kinematics::PlatePose& plate) const {
    const Eigen::Matrix3d r = plate.rotation();
    const Eigen::Vector3d c = plate.centre();
    cv::Matx33d plateRotation;
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k)
            plateRotation(i, k) = r(i, k);
    }
    const cv::Matx33d toCamera = pose_.rotation * plateRotation;
    const cv::Vec3d origin = pose_.rotation * cv::Vec3d(c.x(), c.y(), c.z()) + pose_.translation;
    const cv::Matx33d columns(toCamera(0, 0), toCamera(0, 1), origin[0], toCamera(1, 0),
                              toCamera(1, 1), origin[1], toCamera(2, 0), toCamera(2, 1), origin[2]);
    return camera_.cameraMatrix * columns;
}

cv::Mat CameraRenderer::render(const kinematics::PlatePose& plate) const {
    const cv::Matx33d homography = plateToImage(plate) * textureToPlate_;
    cv::Mat ideal;
    cv::warpPerspective(texture_, ideal, homography, camera_.imageSize, cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, kSurround);
    cv::Mat image;
    cv::remap(ideal, image, mapX_, mapY_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, kSurround);
    return image;
}

cv::Mat CameraRenderer::render(const kinematics::PlatePose& plate, const cv::Point2d& ballM,
                               double radiusM) const {
    cv::Mat image = render(plate);
    // The ball's centre: one radius above its contact point, along the plate normal.
    const Eigen::Vector3d world =
        plate.centre() + plate.rotation() * Eigen::Vector3d(ballM.x, ballM.y, radiusM);
    const cv::Vec3d centre =
        pose_.rotation * cv::Vec3d(world.x(), world.y(), world.z()) + pose_.translation;
    const cv::Vec3d light = pose_.rotation * light_;  // in the camera frame
    const cv::Vec3d orange(20, 110, 255);             // BGR of a table-tennis ball
    const auto& k = camera_.cameraMatrix;
    const double reachPx = 1.3 * k(0, 0) * radiusM / centre[2] + 3;
    const double u0 = k(0, 0) * centre[0] / centre[2] + k(0, 2);
    const double v0 = k(1, 1) * centre[1] / centre[2] + k(1, 2);
    for (int v = std::max(0, int(v0 - reachPx)); v < std::min(image.rows, int(v0 + reachPx)); ++v) {
        for (int u = std::max(0, int(u0 - reachPx)); u < std::min(image.cols, int(u0 + reachPx));
             ++u) {
            // The ray of this (distorted) pixel, through the undistortion map.
            const double x = (mapX_.at<float>(v, u) - k(0, 2)) / k(0, 0);
            const double y = (mapY_.at<float>(v, u) - k(1, 2)) / k(1, 1);
            const cv::Vec3d ray = cv::normalize(cv::Vec3d(x, y, 1.0));
            const double b = ray.dot(centre);
            const double disc = b * b - (centre.dot(centre) - radiusM * radiusM);
            if (disc < 0)
                continue;
            const cv::Vec3d hit = (b - std::sqrt(disc)) * ray;
            const cv::Vec3d normal = (hit - centre) / radiusM;
            const double shade = 0.45 + 0.55 * std::max(0.0, normal.dot(light));
            image.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uchar>(orange[0] * shade),
                                                  cv::saturate_cast<uchar>(orange[1] * shade),
                                                  cv::saturate_cast<uchar>(orange[2] * shade));
        }
    }
    return image;
}

cv::Mat expose(const cv::Mat& image, const ExposureOptions& options) {
    cv::Mat out;
    image.convertTo(out, CV_32FC3, options.gain);
    if (options.motionBlurPx >= 2.0) {
        const int length = static_cast<int>(std::lround(options.motionBlurPx));
        const cv::Mat kernel = cv::Mat::ones(1, length, CV_32F) / static_cast<float>(length);
        cv::filter2D(out, out, -1, kernel);
    }
    if (options.noiseLevels > 0.0) {
        cv::Mat noise(out.size(), CV_32FC3);
        cv::RNG random(options.seed);
        random.fill(noise, cv::RNG::NORMAL, 0.0, options.noiseLevels);
        out += noise;
    }
    cv::Mat result;
    out.convertTo(result, CV_8UC3);  // saturates at 0 and 255, as a sensor clips
    return result;
}

cv::Mat renderFrame(const CameraRenderer& renderer, const CameraFrame& frame, double ballRadiusM) {
    const SimSample& s = *frame.sample;
    return frame.ballOnPlate ? renderer.render(s.plate, {s.ball.xM, s.ball.yM}, ballRadiusM)
                             : renderer.render(s.plate);
}

}  // namespace ballplate::twin
