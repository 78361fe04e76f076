#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ballplate::vision {

/// A camera's intrinsics at the resolution they were measured at.
struct CameraCalibration {
    cv::Matx33d cameraMatrix = cv::Matx33d::eye();  ///< fx, fy, cx, cy in pixels
    /// OpenCV's order: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [τx τy]]]] — 4, 5, 8, 12 or 14.
    std::vector<double> distortion = std::vector<double>(5, 0.0);
    cv::Size imageSize;  ///< pixels
    /// RMS over the calibration views; none when the file did not say.
    std::optional<double> reprojectionErrorPx;
    std::string board;  ///< the board it was measured with
    std::string date;   ///< ISO date of the calibration
    std::string file;   ///< where it was loaded from, for messages (empty if made in memory)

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
