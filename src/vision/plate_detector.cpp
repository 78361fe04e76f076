#include "ballplate/vision/plate_detector.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "ballplate/common/median.hpp"
#include "corner_strength.hpp"
#include "saddle_refinement.hpp"
#include "tilt_doubt.hpp"

namespace ballplate::vision {
namespace {

#if defined(__SANITIZE_THREAD__)
// Under ThreadSanitizer (tools/sanitize.sh --thread) OpenCV runs its parallel loops on the
// calling thread: its worker pool hands images over in code TSan cannot see, and every
// parallel call would read as a race, hiding ours.
const bool kOpenCvSerial = [] {
    cv::setNumThreads(0);
    return true;
}();
#endif

// Four non-collinear coplanar points fix a pose (OpenCV's own minimum); the residual check
// guards the result.
constexpr int kMinimumCorners = 4;
constexpr double kOutlierFloorPx = 1.0;  // a residual under this is never an outlier
// Tracking needs enough corners that losing a few under the ball still leaves a good pose, and a
// residual that says every corner is on its own saddle.
constexpr int kMinimumTrackedCorners = 8;
constexpr double kMaxTrackedReprojectionPx = 0.8;
constexpr int kTrackedWindowRadiusPx = 5;  // the half-width of a tracked corner's refinement
// The structure tensor's smaller eigenvalue (grey levels² / px²) a tracked corner needs: the
// board's saddles give 1000–2800 on the twin's frames and about 240 on the darkest frame the
// tests use (gain 0.35); a blank patch gives under 20 even with σ = 6 sensor noise.
constexpr double kMinCornerStrength = 60.0;
// A corner's distance from where the markers' pose puts it that always counts as agreeing.
constexpr double kMinCornerDriftPx = 1.5;
// The fit a pose may have comes from the camera's own noise (reprojectionLimitPx). Measured fits:
// the twin's frames 0.16 px at worst, the independent ray-traced ones (noise σ 2–4, blur up to
// 1.2 px, 6–16 corners) 0.45 px at worst (both printed by vision_tests): the floor keeps those,
// four times the noise keeps a real camera's good views, and a fit past that is a wrong
// calibration or board file, a bent print or a corner on the wrong edge, not a measurement.
constexpr double kFitFloorPx = 0.6;
constexpr double kFitPerNoise = 4.0;
constexpr double kFitUnknownNoisePx = 1.0;
// How far the ball may have moved since it was seen, as a share of its radius: 4 mm at the
// fastest paths' 0.13 m/s over a 30 fps frame is a fifth of its 2 cm radius.
constexpr double kBallMotionShare = 0.25;
// The two planar solutions count as ambiguous when the worse fits within this of the better.
constexpr double kAmbiguousErrorRatio = 2.0;
constexpr double kAmbiguousErrorFloorPx = 0.3;

// Keeps the corners whose `distancesPx` are within `limitPx`, if at least `minimum` are; true
// when some went.
bool keepWithin(std::vector<cv::Point2f>& corners, std::vector<int>& ids,
                const std::vector<double>& distancesPx, double limitPx, int minimum) {
    std::vector<cv::Point2f> keptCorners;
    std::vector<int> keptIds;
    for (std::size_t i = 0; i < corners.size(); ++i) {
        if (distancesPx[i] <= limitPx) {
            keptCorners.push_back(corners[i]);
            keptIds.push_back(ids[i]);
        }
    }
    if (keptIds.size() == ids.size() || static_cast<int>(keptIds.size()) < minimum)
        return false;
    corners = std::move(keptCorners);
    ids = std::move(keptIds);
    return true;
}

// Drops the corners a pose cannot explain (residual over max(floor, 3 × median)). False when
// none would go or fewer than `minimum` would stay: then the pose at hand stands.
bool dropUnexplained(std::vector<cv::Point2f>& corners, std::vector<int>& ids,
                     const std::vector<double>& residuals, int minimum) {
    return keepWithin(corners, ids, residuals, std::max(kOutlierFloorPx, 3.0 * median(residuals)),
                      minimum);
}

double rootMeanSquare(const std::vector<double>& values) {
    double sum = 0.0;
    for (double v : values)
        sum += v * v;
    return std::sqrt(sum / static_cast<double>(values.size()));
}

}  // namespace

PlateObservation PlateDetector::poseFromMarkers(
    const std::vector<std::vector<cv::Point2f>>& markerCorners, const std::vector<int>& markerIds,
    PlateObservation out) const {
    // Corners can be too few or collinear (half the board hidden); the markers' own corners,
    // four each, still fix the pose, if less precisely.
    if (markerIds.size() < 2) {
        out.reason = "too few markers for a pose (" + std::to_string(markerIds.size()) + ")";
        return out;
    }
    const cv::Ptr<cv::aruco::Board> board = charuco_.staticCast<cv::aruco::Board>();
    std::vector<cv::Point3f> objectPoints;
    std::vector<cv::Point2f> imagePoints;
    cv::aruco::getBoardObjectAndImagePoints(board, markerCorners, markerIds, objectPoints,
                                            imagePoints);
    if (!solvePlanar(objectPoints, imagePoints, &out.rvec, &out.tvec, &out.reprojectionPx)) {
        out.reason = "pose estimation failed";
        return out;
    }
    out.fromMarkers = true;
    out.coverage = coverageOf(objectPoints, true);
    out.tiltSigmaDeg = detail::tiltSigmaDeg(objectPoints, imagePoints, out.rvec, out.tvec, camera_);
    // As strict as a pose from the corners: the markers' corners are less precise, not excused.
    if (out.reprojectionPx > maxReprojectionPx_) {
        std::ostringstream why;
        why << std::fixed << std::setprecision(2) << "the markers' pose fits at "
            << out.reprojectionPx << " px RMS (this camera's views fit within "
            << maxReprojectionPx_ << " px)";
        out.reason = why.str();
        return out;
    }
    out.found = true;
    return out;
}

bool PlateDetector::solvePlanar(const std::vector<cv::Point3f>& objectPoints,
                                const std::vector<cv::Point2f>& imagePoints, cv::Vec3d* rvec,
                                cv::Vec3d* tvec, double* errorPx) const {
    // IPPE is made for planar targets and returns both solutions of the planar ambiguity.
    std::vector<cv::Mat> rvecs, tvecs;
    std::vector<double> errors;
    const cv::Mat k(camera_.cameraMatrix);
    const cv::Mat dist(camera_.distortion);
    try {
        cv::solvePnPGeneric(objectPoints, imagePoints, k, dist, rvecs, tvecs, false,
                            cv::SOLVEPNP_IPPE, cv::noArray(), cv::noArray(), errors);
    } catch (const cv::Exception&) {
        return false;  // degenerate points (all collinear)
    }
    if (rvecs.empty())
        return false;
    std::size_t best =
        static_cast<std::size_t>(std::min_element(errors.begin(), errors.end()) - errors.begin());
    if (rvecs.size() == 2 && expectedNormal_) {
        // When the points cannot tell the two apart, the one nearer the expected orientation.
        const std::size_t other = 1 - best;
        auto normalOf = [&](std::size_t i) { return boardNormalInCamera(cv::Vec3d(rvecs[i])); };
        if (errors[other] < kAmbiguousErrorRatio * errors[best] + kAmbiguousErrorFloorPx &&
            normalOf(other).dot(*expectedNormal_) > normalOf(best).dot(*expectedNormal_))
            best = other;
    }
    auto rmsOf = [&](const cv::Vec3d& r, const cv::Vec3d& t) {
        return rootMeanSquare(residualsPx(objectPoints, imagePoints, r, t));
    };
    *rvec = cv::Vec3d(rvecs[best]);
    *tvec = cv::Vec3d(tvecs[best]);
    *errorPx = rmsOf(*rvec, *tvec);
    // IPPE is closed-form; the iterative solver polishes it, kept only where it fits better
    // (on a weak, half-hidden board it can slide into the other solution's basin).
    cv::Vec3d refinedR = *rvec, refinedT = *tvec;
    cv::solvePnP(objectPoints, imagePoints, k, dist, refinedR, refinedT, true,
                 cv::SOLVEPNP_ITERATIVE);
    const double refinedError = rmsOf(refinedR, refinedT);
    if (refinedError < *errorPx) {
        *rvec = refinedR;
        *tvec = refinedT;
        *errorPx = refinedError;
    }
    return std::isfinite(*errorPx);
}

std::vector<cv::Point3f> PlateDetector::cornerObjectPoints(const std::vector<int>& ids) const {
    std::vector<cv::Point3f> objectPoints;
    for (int id : ids)
        objectPoints.push_back(charuco_->chessboardCorners[static_cast<std::size_t>(id)]);
    return objectPoints;
}

std::vector<double> PlateDetector::residualsPx(const std::vector<cv::Point3f>& objectPoints,
                                               const std::vector<cv::Point2f>& imagePoints,
                                               const cv::Vec3d& rvec, const cv::Vec3d& tvec) const {
    std::vector<cv::Point2f> projected;
    cv::projectPoints(objectPoints, rvec, tvec, cv::Mat(camera_.cameraMatrix),
                      cv::Mat(camera_.distortion), projected);
    std::vector<double> residuals;
    for (std::size_t i = 0; i < imagePoints.size(); ++i)
        residuals.push_back(cv::norm(projected[i] - imagePoints[i]));
    return residuals;
}

cv::Vec3d boardNormalInCamera(const cv::Vec3d& rvec) {
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    // Board z points into the print; the printed side faces out along −z.
    return -cv::Vec3d(r(0, 2), r(1, 2), r(2, 2));
}

cv::Vec3d PlateObservation::normalInCamera() const {
    return boardNormalInCamera(rvec);
}

double cornerNoisePx(const std::vector<PlateObservation>& stillPoses) {
    std::vector<double> fits;
    for (const auto& pose : stillPoses)
        fits.push_back(pose.reprojectionPx);
    return median(fits);
}

double reprojectionLimitPx(std::optional<double> noisePx) {
    if (!noisePx)
        return kFitUnknownNoisePx;
    return std::max(kFitFloorPx, kFitPerNoise * *noisePx);
}

namespace {

// The area of the convex hull of board points (their x and y: the board is the plane z = 0).
double hullArea(const std::vector<cv::Point3f>& points) {
    std::vector<cv::Point2f> flat, hull;
    for (const auto& p : points)
        flat.emplace_back(p.x, p.y);
    if (flat.size() < 3)
        return 0.0;
    cv::convexHull(flat, hull);
    return cv::contourArea(hull);
}

double markerArea(const cv::aruco::CharucoBoard& board) {
    std::vector<cv::Point3f> all;
    for (const auto& marker : board.objPoints)
        all.insert(all.end(), marker.begin(), marker.end());
    return hullArea(all);
}

}  // namespace

PlateDetector::PlateDetector(const PlateBoard& board, const CameraCalibration& camera)
    : board_(board),
      camera_(camera),
      charuco_(board.charucoBoard()),
      maxReprojectionPx_(reprojectionLimitPx(camera.reprojectionErrorPx)),
      cornerAreaM2_(hullArea(charuco_->chessboardCorners)),
      markerAreaM2_(markerArea(*charuco_)) {}

double PlateDetector::coverageOf(const std::vector<cv::Point3f>& objectPoints, bool markers) const {
    const double whole = markers ? markerAreaM2_ : cornerAreaM2_;
    return whole > 0.0 ? hullArea(objectPoints) / whole : 0.0;
}

namespace {

cv::Mat toGray(const cv::Mat& image) {
    if (image.channels() != 3)
        return image;
    cv::Mat gray;
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    return gray;
}

}  // namespace

PlateObservation PlateDetector::detect(const cv::Mat& image) const {
    const cv::Mat gray = toGray(image);
    return detectIn(gray, cv::Rect(0, 0, gray.cols, gray.rows));
}

PlateObservation PlateDetector::track(const cv::Mat& gray, const PlateObservation& previous) const {
    PlateObservation out;
    const cv::Mat k(camera_.cameraMatrix);
    const cv::Mat dist(camera_.distortion);
    std::vector<cv::Point2f> predicted;
    cv::projectPoints(charuco_->chessboardCorners, previous.rvec, previous.tvec, k, dist,
                      predicted);
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    const cv::Rect inside(8, 8, gray.cols - 16, gray.rows - 16);
    for (std::size_t i = 0; i < predicted.size(); ++i) {
        if (inside.contains(predicted[i])) {
            corners.push_back(predicted[i]);
            ids.push_back(static_cast<int>(i));
        }
    }
    if (static_cast<int>(ids.size()) < kMinimumTrackedCorners)
        return out;
    cv::cornerSubPix(gray, corners, {kTrackedWindowRadiusPx, kTrackedWindowRadiusPx}, {-1, -1},
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 20, 0.01));
    // Where the board is not (it moved, or another scene), refinement finds no saddle and
    // leaves a corner where it was predicted; the pose would then confirm itself. Keep only
    // corners with a real saddle under them.
    std::vector<cv::Point2f> saddles;
    std::vector<int> saddleIds;
    for (std::size_t i = 0; i < corners.size(); ++i) {
        if (detail::cornerStrength(gray, corners[i]) >= kMinCornerStrength) {
            saddles.push_back(corners[i]);
            saddleIds.push_back(ids[i]);
        }
    }
    if (static_cast<int>(saddleIds.size()) < kMinimumTrackedCorners)
        return out;
    corners = std::move(saddles);
    ids = std::move(saddleIds);
    dropCornersByTheBall(corners, ids, kTrackedWindowRadiusPx, kMinimumTrackedCorners);
    out.rvec = previous.rvec;
    out.tvec = previous.tvec;
    std::vector<double> residuals;
    for (int pass = 0; pass < 2; ++pass) {
        const std::vector<cv::Point3f> objectPoints = cornerObjectPoints(ids);
        cv::solvePnP(objectPoints, corners, k, dist, out.rvec, out.tvec, true,
                     cv::SOLVEPNP_ITERATIVE);
        residuals = residualsPx(objectPoints, corners, out.rvec, out.tvec);
        if (!dropUnexplained(corners, ids, residuals, kMinimumTrackedCorners))
            break;
    }
    out.reprojectionPx = rootMeanSquare(residuals);
    // A corner that slid onto another saddle leaves a residual no outlier pass removes.
    if (out.reprojectionPx > std::min(kMaxTrackedReprojectionPx, maxReprojectionPx_))
        return PlateObservation{};
    out.corners = static_cast<int>(ids.size());
    const std::vector<cv::Point3f> objectPoints = cornerObjectPoints(ids);
    out.coverage = coverageOf(objectPoints, false);
    out.tiltSigmaDeg = detail::tiltSigmaDeg(objectPoints, corners, out.rvec, out.tvec, camera_);
    out.markers = previous.markers;
    out.cornerPixels = corners;
    out.found = true;
    return out;
}

PlateObservation PlateDetector::detect(const cv::Mat& image,
                                       const PlateObservation& previous) const {
    const cv::Mat gray = toGray(image);
    const cv::Rect frame(0, 0, gray.cols, gray.rows);
    if (previous.found && !previous.fromMarkers) {
        const PlateObservation tracked = track(gray, previous);
        if (tracked.found)
            return tracked;
    }
    if (previous.found) {
        // Where the last pose puts the whole board, with room for a frame's worth of motion.
        const float w = static_cast<float>(board_.squaresX * board_.squareM);
        const float h = static_cast<float>(board_.squaresY * board_.squareM);
        const std::vector<cv::Point3f> outline{{0, 0, 0}, {w, 0, 0}, {w, h, 0}, {0, h, 0}};
        std::vector<cv::Point2f> projected;
        cv::projectPoints(outline, previous.rvec, previous.tvec, cv::Mat(camera_.cameraMatrix),
                          cv::Mat(camera_.distortion), projected);
        cv::Rect window = cv::boundingRect(projected);
        const int margin = std::max(window.width, window.height) / 6;
        window = cv::Rect(window.x - margin, window.y - margin, window.width + 2 * margin,
                          window.height + 2 * margin) &
                 frame;
        if (window.area() > 0) {
            const PlateObservation fast = detectIn(gray, window);
            if (fast.found && fast.markers >= previous.markers - 1)
                return fast;
        }
    }
    return detectIn(gray, frame);
}

PlateObservation PlateDetector::detectIn(const cv::Mat& fullGray, const cv::Rect& window) const {
    PlateObservation out;
    const cv::Mat gray = fullGray(window);
    std::vector<std::vector<cv::Point2f>> markerCorners;
    std::vector<int> markerIds;
    findMarkers(gray, charuco_->dictionary, markerCorners, markerIds);
    // A marker this board does not hold is something else in view (or a false find in a
    // pattern): it is no evidence of the board.
    std::vector<std::vector<cv::Point2f>> boardCorners;
    std::vector<int> boardIds;
    for (std::size_t i = 0; i < markerIds.size(); ++i) {
        if (std::find(charuco_->ids.begin(), charuco_->ids.end(), markerIds[i]) !=
            charuco_->ids.end()) {
            boardCorners.push_back(markerCorners[i]);
            boardIds.push_back(markerIds[i]);
        }
    }
    markerCorners.swap(boardCorners);
    markerIds.swap(boardIds);
    out.markers = static_cast<int>(markerIds.size());
    const cv::Point2f offset(static_cast<float>(window.x), static_cast<float>(window.y));
    if (markerIds.empty()) {
        out.reason = "no markers";
        return out;
    }
    const cv::Mat k(camera_.cameraMatrix);
    const cv::Mat dist(camera_.distortion);
    std::vector<cv::Point2f> corners;
    std::vector<int> cornerIds;
    // Without the camera matrix OpenCV interpolates by local homographies and then refines each
    // corner to sub-pixel accuracy, which is the more precise of its two methods.
    cv::aruco::interpolateCornersCharuco(markerCorners, markerIds, gray, charuco_, corners,
                                         cornerIds);
    // Back into whole-frame pixels, where the intrinsics apply.
    for (auto& marker : markerCorners) {
        for (auto& c : marker)
            c += offset;
    }
    for (auto& c : corners)
        c += offset;
    out.markerPixels = markerCorners;
    const double cornerMarginPx = marginPx(squarePx(markerCorners));
    detail::refineSaddles(fullGray, corners, cornerMarginPx);
    dropCornersByTheBall(corners, cornerIds, detail::saddleWindowRadius(cornerMarginPx),
                         kMinimumCorners);
    dropDriftedCorners(markerCorners, markerIds, corners, cornerIds);
    out.corners = static_cast<int>(cornerIds.size());
    auto cornerPose = [&] {
        double errorPx = 0.0;
        return solvePlanar(cornerObjectPoints(cornerIds), corners, &out.rvec, &out.tvec, &errorPx);
    };
    if (out.corners < kMinimumCorners || !cornerPose())
        return poseFromMarkers(markerCorners, markerIds, out);
    // Pose, then once more without the corners it cannot explain (a corner refined onto the
    // wrong edge, a marker half hidden).
    std::vector<double> residuals;
    for (int pass = 0; pass < 2; ++pass) {
        if (pass > 0 && !cornerPose()) {
            out.reason = "pose estimation failed";
            return out;
        }
        residuals = residualsPx(cornerObjectPoints(cornerIds), corners, out.rvec, out.tvec);
        if (!dropUnexplained(corners, cornerIds, residuals, kMinimumCorners))
            break;
    }
    out.corners = static_cast<int>(cornerIds.size());
    out.reprojectionPx = rootMeanSquare(residuals);
    const std::vector<cv::Point3f> objectPoints = cornerObjectPoints(cornerIds);
    out.coverage = coverageOf(objectPoints, false);
    out.tiltSigmaDeg = detail::tiltSigmaDeg(objectPoints, corners, out.rvec, out.tvec, camera_);
    if (out.reprojectionPx > maxReprojectionPx_) {
        std::ostringstream why;
        why << std::fixed << std::setprecision(2) << "the board's pose fits its corners at "
            << out.reprojectionPx << " px RMS (this camera's views fit within "
            << maxReprojectionPx_ << " px): is the calibration this camera's, and the board file "
            << "this print's?";
        out.reason = why.str();
        return out;
    }
    out.cornerPixels = corners;
    out.found = true;
    return out;
}

void PlateDetector::dropCornersByTheBall(std::vector<cv::Point2f>& corners, std::vector<int>& ids,
                                         double windowPx, int minimum) const {
    if (!ballToAvoid_ || corners.empty())
        return;
    const cv::Point2d centre((*ballToAvoid_)[0], (*ballToAvoid_)[1]);
    const double radiusPx = (*ballToAvoid_)[2];
    // A window reaches the outline when its centre is within its half-diagonal of it.
    const double reachPx = (1.0 + kBallMotionShare) * radiusPx + std::sqrt(2.0) * windowPx;
    std::vector<double> clearancePx;
    for (const auto& c : corners)
        clearancePx.push_back(reachPx - cv::norm(cv::Point2d(c) - centre));
    keepWithin(corners, ids, clearancePx, 0.0, minimum);
}

double PlateDetector::marginPx(double squarePx) const {
    return squarePx * (charuco_->getSquareLength() - charuco_->getMarkerLength()) /
           (2.0 * charuco_->getSquareLength());
}

double PlateDetector::squarePx(const std::vector<std::vector<cv::Point2f>>& markerCorners) const {
    double sidePx = 0.0;
    for (const auto& m : markerCorners)
        sidePx += cv::norm(m[0] - m[1]) + cv::norm(m[1] - m[2]);
    sidePx /= 2.0 * static_cast<double>(markerCorners.size());
    return sidePx * charuco_->getSquareLength() / charuco_->getMarkerLength();
}

void PlateDetector::dropDriftedCorners(const std::vector<std::vector<cv::Point2f>>& markerCorners,
                                       const std::vector<int>& markerIds,
                                       std::vector<cv::Point2f>& corners,
                                       std::vector<int>& ids) const {
    // Sub-pixel refinement can walk from a chessboard corner onto a corner of a marker's white
    // margin when that margin is a few pixels wide (a small or distant board): the corner then
    // lands about a margin's diagonal off. The markers' own pose predicts every corner to about
    // a pixel, so a corner that far from its prediction is dropped.
    const PlateObservation fromMarkers = poseFromMarkers(markerCorners, markerIds, {});
    if (!fromMarkers.found || ids.empty())
        return;
    const double limitPx =
        std::max(kMinCornerDriftPx, 0.5 * std::sqrt(2.0) * marginPx(squarePx(markerCorners)));
    keepWithin(corners, ids,
               residualsPx(cornerObjectPoints(ids), corners, fromMarkers.rvec, fromMarkers.tvec),
               limitPx, kMinimumCorners);
}

}  // namespace ballplate::vision
