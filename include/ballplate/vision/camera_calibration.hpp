#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace ballplate::vision {

/// A camera's intrinsics at the resolution they were measured at.
struct CameraCalibration {
    cv::Matx33d cameraMatrix = cv::Matx33d::eye();  ///< fx, fy, cx, cy in pixels
    cv::Vec<double, 5> distortion{};                ///< k1, k2, p1, p2, k3
    cv::Size imageSize;                             ///< pixels
    double reprojectionErrorPx = 0.0;               ///< RMS over the calibration views
    std::string board;                              ///< the board it was measured with
    std::string date;                               ///< ISO date of the calibration
    std::string file;  ///< where it was loaded from, for messages (empty if made in memory)

    /// The same camera at `size`: focal lengths and centre scale with the resolution. Throws
    /// config::ConfigError if `size` has another aspect ratio (a crop, not a scaling).
    CameraCalibration scaledTo(const cv::Size& size) const;
};

/// Reads OpenCV FileStorage YAML (camera_matrix, distortion_coefficients, image_width,
/// image_height, avg_reprojection_error, board, date); throws config::ConfigError naming the
/// file and the key that is missing or wrong.
CameraCalibration loadCameraCalibration(const std::string& path);

/// Writes the YAML form atomically (a crash never leaves half a file).
void saveCameraCalibration(const std::string& path, const CameraCalibration& calibration);

/// Imports the old program's JSON {ret, mtx, dist}; it never recorded the resolution, so the
/// caller states it. Throws config::ConfigError naming the file and key.
CameraCalibration importLegacyJsonCalibration(const std::string& path, const cv::Size& imageSize);

}  // namespace ballplate::vision
