#pragma once
// A second source of test frames, made independently of the twin's renderer: the plate and its
// board are ray-traced (no homography warp, no OpenCV lens model), the lens follows the
// one-parameter division model, the ball is a shaded sphere hit by the same rays, and the
// light, noise and blur vary. The pipeline gets the calibration a lab would measure: OpenCV's
// model fitted to this lens by cv::calibrateCamera, not the lens itself.
#include <opencv2/core.hpp>

#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/plate_board.hpp"

namespace ballplate::vision::testing_support {

/// A camera of the division model: x_undistorted = x_distorted / (1 + lambda r²), in normalised
/// coordinates; lambda < 0 is barrel distortion.
struct DivisionLens {
    double fx = 1100, fy = 1100, cx = 645, cy = 355;
    double lambda = -0.08;
    cv::Size size{1280, 720};
    /// The pixel a camera-frame point lands on.
    cv::Point2d project(const cv::Vec3d& pointInCamera) const;
    /// The camera-frame ray (z = 1) through a pixel.
    cv::Vec3d ray(double u, double v) const;
    /// OpenCV's five-coefficient model fitted to this lens (what a calibration would give).
    CameraCalibration fittedCalibration() const;
};

/// Where the camera is: `distanceM` from the plate centre, `obliqueDeg` off the level plate's
/// normal toward azimuth `azimuthDeg`, looking at the centre, image up toward the plate's +y.
struct Placement {
    double distanceM = 0.6;
    double obliqueDeg = 0.0;
    double azimuthDeg = 0.0;
};

/// The level plate's up normal in the frame of a camera at `where`.
cv::Vec3d levelNormalInCamera(const Placement& where);

/// How the light and the sensor spoil the picture.
struct Conditions {
    double brightness = 1.0;  ///< the light's overall level (1 nominal)
    double gradient = 0.0;    ///< its change across the plate, ± this fraction at the edges
    double noiseSigma = 2.0;  ///< grey levels, Gaussian
    double blurSigmaPx = 0.0;
};

/// One frame's truth: the plate's up normal and the ball's contact point.
struct TracedTruth {
    cv::Vec3d normalInCamera;
    cv::Point2d ballM;  ///< plate frame: centre origin, +x right, +y up
};

/// Ray-traces the plate tilted by `alphaDeg` about its x axis then `betaDeg` about its y axis,
/// with the ball resting at `ballM` (radius `ballRadiusM`).
cv::Mat traceScene(const PlateBoard& board, const DivisionLens& lens, const Placement& where,
                   double alphaDeg, double betaDeg, const cv::Point2d& ballM, double ballRadiusM,
                   const Conditions& conditions, int seed, TracedTruth* truth);

}  // namespace ballplate::vision::testing_support
