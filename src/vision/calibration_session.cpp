#include "ballplate/vision/calibration_session.hpp"

#include "file_helpers.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace ballplate::vision {
namespace {

// Mean distance between the corners two views share (infinity when they share none).
double meanSharedDistancePx(const CalibrationView& a, const CalibrationView& b) {
    std::map<int, cv::Point2f> byId;
    for (std::size_t i = 0; i < b.ids.size(); ++i)
        byId[b.ids[i]] = b.corners[i];
    double sum = 0.0;
    int shared = 0;
    for (std::size_t i = 0; i < a.ids.size(); ++i) {
        const auto it = byId.find(a.ids[i]);
        if (it == byId.end())
            continue;
        sum += cv::norm(a.corners[i] - it->second);
        ++shared;
    }
    return shared == 0 ? INFINITY : sum / shared;
}

}  // namespace

CalibrationSession::CalibrationSession(const PlateBoard& board, const cv::Size& imageSize,
                                       const CaptureRules& rules)
    : board_(board), imageSize_(imageSize), rules_(rules), charuco_(board.charucoBoard()) {}

CaptureVerdict CalibrationSession::judge(const cv::Mat& frame, CalibrationView* view,
                                         double* tiltDeg) const {
    cv::Mat gray;
    if (frame.channels() == 3) {
        cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    } else {
        gray = frame;
    }
    std::vector<std::vector<cv::Point2f>> markers;
    std::vector<int> markerIds;
    findMarkers(gray, charuco_->dictionary, markers, markerIds);
    if (markerIds.empty())
        return CaptureVerdict::NoBoard;
    cv::aruco::interpolateCornersCharuco(markers, markerIds, gray, charuco_, view->corners,
                                         view->ids);
    if (static_cast<int>(view->ids.size()) < rules_.minCorners)
        return CaptureVerdict::TooFewCorners;
    // The board's tilt from the view, without intrinsics: the local Jacobian of its homography
    // at the board's centre tells how foreshortened it is (the ratio of its singular values is
    // the cosine of the tilt for a distant camera).
    std::vector<cv::Point2f> board;
    for (int id : view->ids) {
        const cv::Point3f p = charuco_->chessboardCorners[static_cast<std::size_t>(id)];
        board.emplace_back(p.x, p.y);
    }
    const cv::Mat h = cv::findHomography(board, view->corners);
    if (h.empty())
        return CaptureVerdict::TooFewCorners;
    const cv::Matx33d hm(h);
    const double cx = board_.squaresX * board_.squareM / 2,
                 cy = board_.squaresY * board_.squareM / 2;
    const double w = hm(2, 0) * cx + hm(2, 1) * cy + hm(2, 2);
    const double u = (hm(0, 0) * cx + hm(0, 1) * cy + hm(0, 2)) / w;
    const double v = (hm(1, 0) * cx + hm(1, 1) * cy + hm(1, 2)) / w;
    const cv::Matx22d jacobian((hm(0, 0) - u * hm(2, 0)) / w, (hm(0, 1) - u * hm(2, 1)) / w,
                               (hm(1, 0) - v * hm(2, 0)) / w, (hm(1, 1) - v * hm(2, 1)) / w);
    cv::Mat singular;
    cv::SVD::compute(cv::Mat(jacobian), singular);
    const double ratio = singular.at<double>(1) / singular.at<double>(0);
    *tiltDeg = std::acos(std::clamp(ratio, 0.0, 1.0)) * 180.0 / CV_PI;
    if (*tiltDeg > rules_.maxTiltDeg)
        return CaptureVerdict::TooTilted;
    return CaptureVerdict::Kept;
}

bool CalibrationSession::novel(const CalibrationView& view) const {
    for (const auto& kept : views_) {
        if (meanSharedDistancePx(view, kept) < rules_.minNoveltyPx)
            return false;
    }
    return true;
}

CaptureVerdict CalibrationSession::offer(const cv::Mat& frame) {
    CalibrationView view;
    double tilt = 0.0;
    const CaptureVerdict verdict = judge(frame, &view, &tilt);
    if (verdict != CaptureVerdict::Kept) {
        previous_.reset();
        stillCount_ = 0;
        return verdict;
    }
    const bool still = previous_ && meanSharedDistancePx(view, *previous_) <= rules_.stillPx;
    stillCount_ = still ? stillCount_ + 1 : 0;
    previous_ = view;
    if (stillCount_ + 1 < rules_.stillFrames)
        return CaptureVerdict::NotStill;
    if (!novel(view))
        return CaptureVerdict::TooSimilar;
    views_.push_back(view);
    stillCount_ = 0;
    calibrated_ = false;
    return CaptureVerdict::Kept;
}

CaptureVerdict CalibrationSession::add(const cv::Mat& frame) {
    CalibrationView view;
    double tilt = 0.0;
    const CaptureVerdict verdict = judge(frame, &view, &tilt);
    if (verdict != CaptureVerdict::Kept)
        return verdict;
    if (!novel(view))
        return CaptureVerdict::TooSimilar;
    views_.push_back(view);
    calibrated_ = false;
    return CaptureVerdict::Kept;
}

std::optional<CameraCalibration> CalibrationSession::calibrate() {
    if (views_.size() < 4)
        return std::nullopt;
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<std::vector<int>> ids;
    for (const auto& v : views_) {
        corners.push_back(v.corners);
        ids.push_back(v.ids);
    }
    cv::Mat k, dist, perViewError;
    std::vector<cv::Mat> rvecs, tvecs;
    const double rms =
        cv::aruco::calibrateCameraCharuco(corners, ids, charuco_, imageSize_, k, dist, rvecs, tvecs,
                                          cv::noArray(), cv::noArray(), perViewError);
    for (std::size_t i = 0; i < views_.size(); ++i)
        views_[i].errorPx = perViewError.at<double>(static_cast<int>(i));
    calibrated_ = true;
    CameraCalibration result;
    result.cameraMatrix = cv::Matx33d(k);
    result.distortion.assign(dist.begin<double>(), dist.end<double>());
    result.imageSize = imageSize_;
    result.reprojectionErrorPx = rms;
    result.board = board_.describe();
    result.date = detail::todayIso();
    return result;
}

std::optional<std::size_t> CalibrationSession::worstView() const {
    if (!calibrated_ || views_.empty())
        return std::nullopt;
    const auto worst =
        std::max_element(views_.begin(), views_.end(),
                         [](const auto& a, const auto& b) { return a.errorPx < b.errorPx; });
    return static_cast<std::size_t>(worst - views_.begin());
}

void CalibrationSession::removeView(std::size_t index) {
    if (index >= views_.size())
        return;
    views_.erase(views_.begin() + static_cast<std::ptrdiff_t>(index));
    calibrated_ = false;
}

cv::Mat CalibrationSession::coverage() const {
    cv::Mat grid(6, 8, CV_32S, cv::Scalar(0));
    for (const auto& v : views_) {
        for (const auto& c : v.corners) {
            const int gx = std::clamp(static_cast<int>(c.x * 8 / imageSize_.width), 0, 7);
            const int gy = std::clamp(static_cast<int>(c.y * 6 / imageSize_.height), 0, 5);
            ++grid.at<int>(gy, gx);
        }
    }
    return grid;
}

}  // namespace ballplate::vision
