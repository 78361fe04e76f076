#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/plate_board.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::vision {

/// HSV window for the ball. Hue is OpenCV's 0–179; hueMin > hueMax wraps through 0 (for red).
struct HsvRange {
    int hueMin = 0, hueMax = 25;
    int satMin = 120, satMax = 255;
    // Low enough for the shaded side of the ball in a dark frame; white and grey fail on S.
    int valMin = 30, valMax = 255;

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;

    bool operator==(const HsvRange&) const = default;
};

/// A colour window around what `bgr` shows within `radiusPx` of `pixel` (a click on the
/// ball): the median hue ± 12 (wrapping through red), and saturation and value down to well
/// below the median so the shaded side still counts. Nothing if the pixel is off the image or
/// the patch has too little colour to pick (white plate, black marker).
std::optional<HsvRange> hsvRangeAround(const cv::Mat& bgr, const cv::Point& pixel, int radiusPx);

/// How a ball candidate must look.
struct BallDetectorSettings {
    HsvRange hsv;
    int erodeIterations = 1;
    int dilateIterations = 1;
    double minRadiusPx = 6.0;
    double maxRadiusPx = 120.0;  ///< a long lens (1400 px) 0.4 m away shows the ball at 81 px
    double minRoundness = 0.75;  ///< contour area / enclosing-circle area
    double ballRadiusM = 0.020;
    int searchWindowPx = 120;  ///< with a prediction, threshold only this far around it first

    std::string validate() const;

    bool operator==(const BallDetectorSettings&) const = default;
};

/// The ball in one frame.
struct BallObservation {
    bool found = false;
    std::string reason;
    cv::Point2d imageCentre;  ///< enclosing-circle centre, pixels
    double radiusPx = 0.0;
    /// The image radius the whole ball has where it was found (from the plate's pose and the
    /// ball's size): a blob far smaller is a part of it, a mask that keeps only its highlight.
    double expectedRadiusPx = 0.0;
    double roundness = 0.0;
    cv::Point2d
        plateM;  ///< the ball's contact point in the plate frame (+x right, +y up in the top view)
};

/// Finds the orange ball and places it on the plate: the camera ray through its centre (not
/// through its outline's centre) meets the plane one ball radius above the plate (the
/// correction the old pipeline lacked).
class BallDetector {
  public:
    BallDetector(const PlateBoard& board, const CameraCalibration& camera,
                 const BallDetectorSettings& settings);

    /// The ball in `bgr`, given the plate's pose in the same frame; the candidate nearest
    /// `predictedPx` wins over a larger one elsewhere.
    BallObservation detect(const cv::Mat& bgr, const PlateObservation& plate,
                           std::optional<cv::Point2d> predictedPx = std::nullopt) const;
    /// The cleaned colour mask of a whole frame (255 where the ball's colour is), for display.
    cv::Mat mask(const cv::Mat& bgr) const;
    /// The image radius of the whole ball resting at `plateM` on `plate` (its centre's distance
    /// from the camera and the lens's focal length).
    double expectedRadiusPx(const cv::Point2d& plateM, const PlateObservation& plate) const;
    /// The pixel → plate mapping alone (ray meets the plane `heightM` above the plate); nothing
    /// if the ray never meets that plane in front of the camera.
    std::optional<cv::Point2d> pixelToPlate(const cv::Point2d& pixel, const PlateObservation& plate,
                                            double heightM) const;
    /// The ray (normalised, undistorted camera coordinates) through the centre of a sphere
    /// whose outline encloses `outlineRadiusPx` about `outlineCentrePx`. Off the lens's axis a
    /// sphere images as an ellipse stretched away from it, whose centre lies outward of that ray:
    /// by about R²/D·tan θ on the plate, 0.2 mm for a 2 cm ball half a metre away 15° off axis.
    cv::Point2d sphereCentreRay(const cv::Point2d& outlineCentrePx, double outlineRadiusPx) const;

  private:
    cv::Point2d normalisedRay(const cv::Point2d& pixel) const;
    std::optional<cv::Point2d> rayToPlate(const cv::Point2d& normalised,
                                          const PlateObservation& plate, double heightM) const;
    // `clipped` is set when the winner touches the window's edge inside the frame (the ball
    // may be cut off there: look again in the whole frame).
    BallObservation detectIn(const cv::Mat& bgr, const cv::Rect& window,
                             const PlateObservation& plate, std::optional<cv::Point2d> predictedPx,
                             bool* clipped = nullptr) const;

    PlateBoard board_;
    CameraCalibration camera_;
    BallDetectorSettings settings_;
};

}  // namespace ballplate::vision
