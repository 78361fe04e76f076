#include "tilt_doubt.hpp"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "ballplate/common/units.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::vision::detail {
namespace {

// d(normal)/d(rvec) by central differences: Rodrigues' own Jacobian is of the matrix, and
// only its third column matters here.
cv::Matx33d normalJacobian(const cv::Vec3d& rvec) {
    constexpr double kStepRad = 1e-6;
    cv::Matx33d j;
    for (int k = 0; k < 3; ++k) {
        cv::Vec3d plus = rvec, minus = rvec;
        plus[k] += kStepRad;
        minus[k] -= kStepRad;
        const cv::Vec3d d =
            (boardNormalInCamera(plus) - boardNormalInCamera(minus)) * (0.5 / kStepRad);
        for (int i = 0; i < 3; ++i)
            j(i, k) = d[i];
    }
    return j;
}

}  // namespace

double tiltSigmaDeg(const std::vector<cv::Point3f>& objectPoints,
                    const std::vector<cv::Point2f>& imagePoints, const cv::Vec3d& rvec,
                    const cv::Vec3d& tvec, const CameraCalibration& camera) {
    constexpr double kUnfixed = std::numeric_limits<double>::infinity();
    const int n = static_cast<int>(objectPoints.size());
    if (n < 4 || imagePoints.size() != objectPoints.size())
        return kUnfixed;
    std::vector<cv::Point2f> projected;
    cv::Mat jacobian;  // 2n rows; columns rvec (3), tvec (3), then the intrinsics
    cv::projectPoints(objectPoints, rvec, tvec, cv::Mat(camera.cameraMatrix),
                      cv::Mat(camera.distortion), projected, jacobian);
    double squares = 0.0;
    for (int i = 0; i < n; ++i) {
        const cv::Point2f d = imagePoints[i] - projected[i];
        squares += d.x * d.x + d.y * d.y;
    }
    // Six parameters are fitted to the 2n coordinates: what is left is the noise's share.
    const double varianceSq = squares / (2.0 * n - 6.0);
    const cv::Mat pose = jacobian.colRange(0, 6);
    cv::Mat information = pose.t() * pose;
    cv::Mat covariance;
    if (cv::invert(information, covariance, cv::DECOMP_SVD) == 0.0)
        return kUnfixed;
    covariance *= varianceSq;
    const cv::Matx33d rotation(covariance(cv::Rect(0, 0, 3, 3)));
    const cv::Matx33d j = normalJacobian(rvec);
    const cv::Matx33d normalCovariance = j * rotation * j.t();
    cv::Mat eigenvalues;
    cv::eigen(cv::Mat(normalCovariance), eigenvalues);
    const double largest = eigenvalues.at<double>(0);
    if (!std::isfinite(largest))
        return kUnfixed;
    return radToDeg(std::sqrt(std::max(0.0, largest)));
}

}  // namespace ballplate::vision::detail
