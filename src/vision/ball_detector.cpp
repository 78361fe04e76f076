#include "ballplate/vision/ball_detector.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "ballplate/common/median.hpp"

namespace ballplate::vision {

std::string HsvRange::validate() const {
    auto in = [](int v, int lo, int hi) { return v >= lo && v <= hi; };
    if (!in(hueMin, 0, 179) || !in(hueMax, 0, 179))
        return "hue must be 0..179 (OpenCV's scale)";
    if (!in(satMin, 0, 255) || !in(satMax, 0, 255) || satMin > satMax)
        return "saturation must be 0..255, min <= max";
    if (!in(valMin, 0, 255) || !in(valMax, 0, 255) || valMin > valMax)
        return "value must be 0..255, min <= max";
    return {};
}

std::string BallDetectorSettings::validate() const {
    if (auto problem = hsv.validate(); !problem.empty())
        return problem;
    if (erodeIterations < 0 || dilateIterations < 0)
        return "erode and dilate counts must be >= 0";
    if (!(minRadiusPx > 0 && maxRadiusPx > minRadiusPx))
        return "radius limits must satisfy 0 < min < max";
    if (!(minRoundness > 0 && minRoundness <= 1))
        return "roundness must be in (0, 1]";
    if (!(ballRadiusM > 0))
        return "ball radius must be > 0";
    return {};
}

BallDetector::BallDetector(const PlateBoard& board, const CameraCalibration& camera,
                           const BallDetectorSettings& settings)
    : board_(board), camera_(camera), settings_(settings) {
    if (auto problem = settings.validate(); !problem.empty())
        throw std::invalid_argument(problem);
}

std::optional<cv::Point2d> BallDetector::pixelToPlate(const cv::Point2d& pixel,
                                                      const PlateObservation& plate,
                                                      double heightM) const {
    return rayToPlate(normalisedRay(pixel), plate, heightM);
}

cv::Point2d BallDetector::normalisedRay(const cv::Point2d& pixel) const {
    std::vector<cv::Point2d> in{pixel}, normalised;
    cv::undistortPoints(in, normalised, cv::Mat(camera_.cameraMatrix), cv::Mat(camera_.distortion));
    return normalised[0];
}

cv::Point2d BallDetector::sphereCentreRay(const cv::Point2d& outlineCentrePx,
                                          double outlineRadiusPx) const {
    const cv::Point2d principalPx(camera_.cameraMatrix(0, 2), camera_.cameraMatrix(1, 2));
    const cv::Point2d outwardPx = outlineCentrePx - principalPx;
    const double outwardNormPx = cv::norm(outwardPx);
    if (outwardNormPx < 1e-9 || !(outlineRadiusPx > 0.0))
        return normalisedRay(outlineCentrePx);
    // The outline's nearest and furthest points from the axis bound the sphere's tangent cone,
    // whose axis (the ray through the centre) halves the angle between them.
    const cv::Point2d stepPx = outwardPx * (outlineRadiusPx / outwardNormPx);
    std::vector<cv::Point2d> in{outlineCentrePx, outlineCentrePx - stepPx,
                                outlineCentrePx + stepPx},
        normalised;
    cv::undistortPoints(in, normalised, cv::Mat(camera_.cameraMatrix), cv::Mat(camera_.distortion));
    const double offAxis = cv::norm(normalised[0]);
    if (offAxis < 1e-9)
        return normalised[0];
    const cv::Point2d outward = normalised[0] / offAxis;
    const double nearRad = std::atan(normalised[1].dot(outward));
    const double farRad = std::atan(normalised[2].dot(outward));
    return outward * std::tan(0.5 * (nearRad + farRad));
}

std::optional<cv::Point2d> BallDetector::rayToPlate(const cv::Point2d& normalised,
                                                    const PlateObservation& plate,
                                                    double heightM) const {
    const cv::Vec3d ray(normalised.x, normalised.y, 1.0);
    // Into the board frame: X_b = Rᵀ(X_c − t). Board z points into the print, so the plane
    // `heightM` above the plate is z_b = −heightM.
    cv::Matx33d r;
    cv::Rodrigues(plate.rvec, r);
    const cv::Vec3d origin = r.t() * (-plate.tvec);
    const cv::Vec3d direction = r.t() * ray;
    if (std::abs(direction[2]) < 1e-9)
        return std::nullopt;  // the ray runs along the plate
    const double s = (-heightM - origin[2]) / direction[2];
    if (!(s > 0.0) || !std::isfinite(s))
        return std::nullopt;  // the plane is behind the camera
    const cv::Vec3d hit = origin + s * direction;
    // Board (x right, y down on the print) → plate (centre origin, +y up on the print).
    return cv::Point2d(hit[0] - board_.plateCentreInBoardM.x,
                       -(hit[1] - board_.plateCentreInBoardM.y));
}

double BallDetector::expectedRadiusPx(const cv::Point2d& plateM,
                                      const PlateObservation& plate) const {
    // The ball's centre in the board frame (z into the print), then in the camera's.
    const cv::Vec3d inBoard(plateM.x + board_.plateCentreInBoardM.x,
                            board_.plateCentreInBoardM.y - plateM.y, -settings_.ballRadiusM);
    cv::Matx33d r;
    cv::Rodrigues(plate.rvec, r);
    const cv::Vec3d inCamera = r * inBoard + cv::Vec3d(plate.tvec);
    const double distanceM = cv::norm(inCamera);
    if (!(distanceM > settings_.ballRadiusM))
        return 0.0;
    const double focalPx = 0.5 * (camera_.cameraMatrix(0, 0) + camera_.cameraMatrix(1, 1));
    // A sphere's outline subtends asin(R / d) from its centre's direction.
    return focalPx * std::tan(std::asin(settings_.ballRadiusM / distanceM));
}

BallObservation BallDetector::detect(const cv::Mat& bgr, const PlateObservation& plate,
                                     std::optional<cv::Point2d> predictedPx) const {
    if (!plate.found) {
        BallObservation out;
        out.reason = "no plate";
        return out;
    }
    const cv::Rect frame(0, 0, bgr.cols, bgr.rows);
    if (predictedPx) {
        // The fast path: only the neighbourhood of the prediction, the whole frame if not there.
        const int r = settings_.searchWindowPx;
        const cv::Rect window = cv::Rect(static_cast<int>(predictedPx->x) - r,
                                         static_cast<int>(predictedPx->y) - r, 2 * r, 2 * r) &
                                frame;
        if (window.area() > 0) {
            bool clipped = false;
            const BallObservation fast = detectIn(bgr, window, plate, predictedPx, &clipped);
            if (fast.found && !clipped)
                return fast;
        }
    }
    return detectIn(bgr, frame, plate, predictedPx);
}

namespace {

// The ball's colour window, cleaned by erosion and dilation: 255 where the ball may be.
cv::Mat ballMask(const cv::Mat& bgr, const BallDetectorSettings& settings) {
    cv::Mat hsv, mask;
    cv::GaussianBlur(bgr, hsv, cv::Size(3, 3), 0);
    cv::cvtColor(hsv, hsv, cv::COLOR_BGR2HSV);
    const HsvRange& h = settings.hsv;
    if (h.hueMin <= h.hueMax) {
        cv::inRange(hsv, cv::Scalar(h.hueMin, h.satMin, h.valMin),
                    cv::Scalar(h.hueMax, h.satMax, h.valMax), mask);
    } else {  // the window wraps through red at 0
        cv::Mat low, high;
        cv::inRange(hsv, cv::Scalar(0, h.satMin, h.valMin),
                    cv::Scalar(h.hueMax, h.satMax, h.valMax), low);
        cv::inRange(hsv, cv::Scalar(h.hueMin, h.satMin, h.valMin),
                    cv::Scalar(179, h.satMax, h.valMax), high);
        mask = low | high;
    }
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5});
    if (settings.erodeIterations > 0)
        cv::erode(mask, mask, kernel, {-1, -1}, settings.erodeIterations);
    if (settings.dilateIterations > 0)
        cv::dilate(mask, mask, kernel, {-1, -1}, settings.dilateIterations);
    return mask;
}

}  // namespace

std::optional<HsvRange> hsvRangeAround(const cv::Mat& bgr, const cv::Point& pixel, int radiusPx) {
    const cv::Rect area =
        cv::Rect(pixel.x - radiusPx, pixel.y - radiusPx, 2 * radiusPx + 1, 2 * radiusPx + 1) &
        cv::Rect(0, 0, bgr.cols, bgr.rows);
    if (bgr.empty() || !area.contains(pixel))
        return std::nullopt;
    cv::Mat hsv;
    cv::cvtColor(bgr(area), hsv, cv::COLOR_BGR2HSV);
    std::vector<int> hues, sats, vals;
    for (int y = 0; y < hsv.rows; ++y) {
        for (int x = 0; x < hsv.cols; ++x) {
            const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
            hues.push_back(p[0]);
            sats.push_back(p[1]);
            vals.push_back(p[2]);
        }
    }
    // Hue is circular: take the median of the hues turned so the patch's first hue sits at 90,
    // away from the wrap.
    const int shift = 90 - hues.front();
    for (int& h : hues)
        h = (h + shift + 180) % 180;
    const int hue = (median(hues) - shift + 180) % 180;
    const int sat = median(sats);
    const int val = median(vals);
    if (sat < 60)
        return std::nullopt;  // white, grey or black: no hue to pick
    HsvRange range;
    range.hueMin = (hue - 12 + 180) % 180;
    range.hueMax = (hue + 12) % 180;
    range.satMin = std::max(40, sat - 90);
    range.satMax = 255;
    range.valMin = std::max(30, val - 150);
    range.valMax = 255;
    return range;
}

cv::Mat BallDetector::mask(const cv::Mat& bgr) const {
    return ballMask(bgr, settings_);
}

BallObservation BallDetector::detectIn(const cv::Mat& fullBgr, const cv::Rect& window,
                                       const PlateObservation& plate,
                                       std::optional<cv::Point2d> predictedPx,
                                       bool* clipped) const {
    BallObservation out;
    const cv::Mat bgr = fullBgr(window);
    cv::Mat mask = ballMask(bgr, settings_);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);

    double bestScore = -1.0;
    bool offPlate = false;
    cv::Rect bestBox;
    for (const auto& contour : contours) {
        cv::Point2f centre;
        float radius = 0;
        cv::minEnclosingCircle(contour, centre, radius);
        centre += cv::Point2f(static_cast<float>(window.x), static_cast<float>(window.y));
        if (radius < settings_.minRadiusPx || radius > settings_.maxRadiusPx)
            continue;
        const double roundness = cv::contourArea(contour) / (CV_PI * radius * radius);
        if (roundness < settings_.minRoundness)
            continue;
        // An orange thing beside the rig is not the ball: it must sit on the plate.
        const auto onPlate =
            rayToPlate(sphereCentreRay(centre, radius), plate, settings_.ballRadiusM);
        if (!onPlate || std::hypot(onPlate->x, onPlate->y) > board_.plateRadiusM) {
            offPlate = true;
            continue;
        }
        // Nearest to the prediction wins; without one, the largest.
        const double score =
            predictedPx ? 1.0 / (1.0 + cv::norm(cv::Point2d(centre) - *predictedPx)) : radius;
        if (score > bestScore) {
            bestScore = score;
            out.imageCentre = centre;
            out.radiusPx = radius;
            out.roundness = roundness;
            out.plateM = *onPlate;
            bestBox = cv::boundingRect(contour);
        }
    }
    if (bestScore < 0) {
        out.reason = contours.empty() ? "no ball-coloured blob"
                     : offPlate       ? "no ball-coloured blob on the plate"
                                      : "no blob of ball size and shape";
        return out;
    }
    if (clipped) {
        // Touching an edge of the window that is not the frame's own edge.
        const cv::Rect frame(0, 0, fullBgr.cols, fullBgr.rows);
        *clipped = (bestBox.x <= 0 && window.x > frame.x) ||
                   (bestBox.y <= 0 && window.y > frame.y) ||
                   (bestBox.br().x >= window.width && window.br().x < frame.br().x) ||
                   (bestBox.br().y >= window.height && window.br().y < frame.br().y);
    }
    out.found = true;
    out.expectedRadiusPx = expectedRadiusPx(out.plateM, plate);
    return out;
}

}  // namespace ballplate::vision
