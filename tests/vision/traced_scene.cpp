#include "traced_scene.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "ballplate/common/units.hpp"

namespace ballplate::vision::testing_support {
namespace {

constexpr int kStickerDpi = 250;  // texture finer than the finest sampling (2 × 3500 px/m)
constexpr int kSupersample = 2;
constexpr double kSampleSmoothing = 0.5;  // of a sample's spacing
constexpr double kAmbient = 0.35;
const cv::Vec3d kBallBgr(35, 125, 245);
constexpr double kTableGrey = 55, kBackgroundGrey = 30;

cv::Matx33d rotationX(double a) {
    return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
}
cv::Matx33d rotationY(double b) {
    return {std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b)};
}

// World → camera for a camera at `where` looking at the plate centre (world = level plate).
cv::Matx33d cameraRotation(const Placement& where, cv::Vec3d* centre) {
    const double t = degToRad(where.obliqueDeg), p = degToRad(where.azimuthDeg);
    *centre = where.distanceM *
              cv::Vec3d(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
    const cv::Vec3d z = -cv::normalize(*centre);
    const cv::Vec3d down(0, -1, 0);
    const cv::Vec3d y = cv::normalize(down - down.dot(z) * z);
    const cv::Vec3d x = y.cross(z);
    return {x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]};
}

double bilinear(const cv::Mat& grey, double u, double v) {
    const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
    if (u0 < 0 || v0 < 0 || u0 + 1 >= grey.cols || v0 + 1 >= grey.rows)
        return kTableGrey;
    const double fu = u - u0, fv = v - v0;
    const uchar* r0 = grey.ptr<uchar>(v0);
    const uchar* r1 = grey.ptr<uchar>(v0 + 1);
    return (1 - fv) * ((1 - fu) * r0[u0] + fu * r0[u0 + 1]) +
           fv * ((1 - fu) * r1[u0] + fu * r1[u0 + 1]);
}

}  // namespace

cv::Point2d DivisionLens::project(const cv::Vec3d& p) const {
    const double xu = p[0] / p[2], yu = p[1] / p[2];
    const double ru = std::hypot(xu, yu);
    double scale = 1.0;
    if (ru > 1e-12 && std::abs(lambda) > 1e-12) {
        const double rd = (1.0 - std::sqrt(1.0 - 4.0 * lambda * ru * ru)) / (2.0 * lambda * ru);
        scale = rd / ru;
    }
    return {fx * xu * scale + cx, fy * yu * scale + cy};
}

cv::Vec3d DivisionLens::ray(double u, double v) const {
    const double xd = (u - cx) / fx, yd = (v - cy) / fy;
    const double f = 1.0 / (1.0 + lambda * (xd * xd + yd * yd));
    return {xd * f, yd * f, 1.0};
}

CameraCalibration DivisionLens::fittedCalibration() const {
    // A lab's calibration: a flat grid seen in many poses, OpenCV's model fitted to it.
    std::vector<std::vector<cv::Point3f>> objects;
    std::vector<std::vector<cv::Point2f>> images;
    std::vector<cv::Point3f> grid;
    for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 13; ++i)
            grid.emplace_back(0.03f * (i - 6), 0.03f * (j - 4), 0.0f);
    for (double tilt : {-25.0, 0.0, 25.0}) {
        for (double turn : {-20.0, 0.0, 20.0}) {
            for (double distance : {0.45, 0.7}) {
                const cv::Matx33d r = rotationX(degToRad(tilt)) * rotationY(degToRad(turn));
                std::vector<cv::Point2f> seen;
                for (const cv::Point3f& g : grid) {
                    const cv::Vec3d p = r * cv::Vec3d(g.x, g.y, g.z) + cv::Vec3d(0, 0, distance);
                    const cv::Point2d pixel = project(p);
                    seen.emplace_back(static_cast<float>(pixel.x), static_cast<float>(pixel.y));
                }
                objects.push_back(grid);
                images.push_back(seen);
            }
        }
    }
    cv::Mat k = (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1), dist;
    std::vector<cv::Mat> rvecs, tvecs;
    CameraCalibration c;
    c.reprojectionErrorPx = cv::calibrateCamera(objects, images, size, k, dist, rvecs, tvecs,
                                                cv::CALIB_USE_INTRINSIC_GUESS);
    c.cameraMatrix = cv::Matx33d(k);
    c.distortion.assign(dist.begin<double>(), dist.end<double>());
    c.imageSize = size;
    return c;
}

cv::Vec3d levelNormalInCamera(const Placement& where) {
    cv::Vec3d eye;
    return cameraRotation(where, &eye) * cv::Vec3d(0, 0, 1);
}

cv::Mat traceScene(const PlateBoard& board, const DivisionLens& lens, const Placement& where,
                   double alphaDeg, double betaDeg, const cv::Point2d& ballM, double ballRadiusM,
                   const Conditions& conditions, int seed, TracedTruth* truth) {
    static thread_local cv::Mat sticker;
    if (sticker.empty()) {
        cv::Mat printed = renderPlateSticker(board, kStickerDpi);
        if (printed.channels() == 3)
            cv::cvtColor(printed, printed, cv::COLOR_BGR2GRAY);
        sticker = printed;
    }
    const double texturePxPerM = kStickerDpi / 0.0254;
    // A pixel integrates the light over its area; a few point samples of a sharp print do not,
    // and put every edge on the sample grid (half a pixel here), which misplaced corners by up
    // to 0.3 px where a square spans few pixels. The print is smoothed to the samples' own
    // spacing first (σ of half a sample at the plate centre, a quarter pixel: far less than
    // any lens blurs).
    const double sampleM = where.distanceM / (lens.fx * kSupersample);
    const double smoothingTexels = kSampleSmoothing * sampleM * texturePxPerM;
    cv::Mat print;
    cv::GaussianBlur(sticker, print, cv::Size(), smoothingTexels);
    cv::Vec3d eye;
    const cv::Matx33d toCamera = cameraRotation(where, &eye);
    const cv::Matx33d toWorld = toCamera.t();
    const cv::Matx33d tilt = rotationX(degToRad(alphaDeg)) * rotationY(degToRad(betaDeg));
    const cv::Matx33d untilt = tilt.t();
    const cv::Vec3d normal = tilt * cv::Vec3d(0, 0, 1);
    const cv::Vec3d ball = tilt * cv::Vec3d(ballM.x, ballM.y, ballRadiusM);
    const cv::Vec3d light = cv::normalize(cv::Vec3d(-0.4, 0.5, 1.0));
    truth->normalInCamera = toCamera * normal;
    truth->ballM = ballM;

    const int width = lens.size.width * kSupersample, height = lens.size.height * kSupersample;
    cv::Mat fine(height, width, CV_32FC3);
    const double radius = board.plateRadiusM;
    for (int row = 0; row < height; ++row) {
        auto* out = fine.ptr<cv::Vec3f>(row);
        const double v = (row + 0.5) / kSupersample - 0.5;
        for (int col = 0; col < width; ++col) {
            const double u = (col + 0.5) / kSupersample - 0.5;
            const cv::Vec3d dir = toWorld * lens.ray(u, v);
            // The sphere first: it stands on the plate, so where it is hit it hides the plate.
            const cv::Vec3d oc = eye - ball;
            const double a = dir.dot(dir), b = oc.dot(dir),
                         c = oc.dot(oc) - ballRadiusM * ballRadiusM;
            const double disc = b * b - a * c;
            cv::Vec3d colour(kBackgroundGrey, kBackgroundGrey, kBackgroundGrey);
            if (disc > 0) {
                const double t = (-b - std::sqrt(disc)) / a;
                const cv::Vec3d hit = eye + t * dir;
                const cv::Vec3d n = (hit - ball) / ballRadiusM;
                const double shade = kAmbient + (1 - kAmbient) * std::max(0.0, n.dot(light));
                colour = shade * conditions.brightness * kBallBgr;
            } else {
                const double facing = normal.dot(dir);
                const double t = -normal.dot(eye) / facing;
                if (std::abs(facing) > 1e-9 && t > 0) {
                    const cv::Vec3d p = untilt * (eye + t * dir);
                    double grey = kTableGrey;
                    if (std::hypot(p[0], p[1]) <= radius) {
                        grey = bilinear(print, print.cols / 2.0 + p[0] * texturePxPerM - 0.5,
                                        print.rows / 2.0 - p[1] * texturePxPerM - 0.5);
                        grey *= conditions.brightness * (1 + conditions.gradient * p[0] / radius);
                    }
                    colour = {grey, grey, grey};
                }
            }
            out[col] = cv::Vec3f(static_cast<float>(colour[0]), static_cast<float>(colour[1]),
                                 static_cast<float>(colour[2]));
        }
    }
    cv::Mat image;
    cv::resize(fine, image, lens.size, 0, 0, cv::INTER_AREA);
    if (conditions.blurSigmaPx > 0)
        cv::GaussianBlur(image, image, cv::Size(), conditions.blurSigmaPx);
    cv::Mat noise(image.size(), CV_32FC3);
    cv::RNG rng(static_cast<std::uint64_t>(seed) * 7919 + 1);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, conditions.noiseSigma);
    image += noise;
    cv::Mat bgr;
    image.convertTo(bgr, CV_8UC3);  // saturates at 0 and 255
    return bgr;
}

}  // namespace ballplate::vision::testing_support
