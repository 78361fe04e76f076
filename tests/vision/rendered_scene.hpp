#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::vision::testing_support {

/// The twin's camera as shipped: 1280×720, mild barrel distortion.
inline CameraCalibration twinCamera() {
    return loadCameraCalibration(ballplate::testing::sourcePath("calib/twin_camera.yml"));
}

/// The shipped plate board.
inline PlateBoard plateBoard() {
    return loadPlateBoard(ballplate::testing::sourcePath("calib/plate_board.json"));
}

/// The twin's camera half a metre above the level plate.
inline twin::CameraRenderer twinRenderer() {
    return twin::CameraRenderer(twinCamera(), twin::CameraPose::lookingDown(0.5, 0.10),
                                plateBoard());
}

/// The angle between the true plate normal and the one the detector saw, in degrees.
inline double normalErrorDeg(const twin::CameraRenderer& renderer,
                             const kinematics::PlatePose& truth, const PlateObservation& seen) {
    const Eigen::Vector3d n = truth.normal();
    const cv::Vec3d expected = renderer.pose().rotation * cv::Vec3d(n.x(), n.y(), n.z());
    const cv::Vec3d got = seen.normalInCamera();
    return radToDeg(
        std::acos(std::min(1.0, expected.dot(got) / cv::norm(expected) / cv::norm(got))));
}

/// The p-quantile (0..1) of `values`.
inline double percentile(std::vector<double> values, double p) {
    std::sort(values.begin(), values.end());
    return values[static_cast<std::size_t>(p * static_cast<double>(values.size() - 1))];
}

}  // namespace ballplate::vision::testing_support
