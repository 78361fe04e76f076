#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "ballplate/vision/camera_calibration.hpp"

namespace ballplate::vision::detail {

/// One standard deviation of the board normal's direction under a pose (degrees): the points'
/// scatter about the pose, carried through how strongly each point fixes the rotation (the
/// projection's Jacobian). Few points, bunched or far away, leave a tilt the fit cannot pin
/// down however well it fits; infinity when the points do not fix the pose at all.
double tiltSigmaDeg(const std::vector<cv::Point3f>& objectPoints,
                    const std::vector<cv::Point2f>& imagePoints, const cv::Vec3d& rvec,
                    const cv::Vec3d& tvec, const CameraCalibration& camera);

}  // namespace ballplate::vision::detail
