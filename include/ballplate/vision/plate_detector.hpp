#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/plate_board.hpp"

namespace ballplate::vision {

/// The plate as one frame showed it.
struct PlateObservation {
    bool found = false;
    std::string reason;           ///< why not, when not found
    cv::Vec3d rvec, tvec;         ///< board frame → camera frame (OpenCV)
    int markers = 0;              ///< ArUco markers seen
    int corners = 0;              ///< ChArUco corners used for the pose
    double reprojectionPx = 0.0;  ///< RMS of the corners against the pose
    bool fromMarkers = false;     ///< too few ChArUco corners: the markers' own corners were used
    /// The share (0..1) of the board's corner area that the points of the pose span: a few
    /// corners bunched together or in a line fix the pose badly.
    double coverage = 0.0;
    /// One standard deviation of the normal's direction that the pose's points leave (degrees):
    /// their scatter about the pose, through how strongly they fix its rotation.
    double tiltSigmaDeg = 0.0;
    std::vector<std::vector<cv::Point2f>> markerPixels;  ///< markers found (none when tracked)
    std::vector<cv::Point2f> cornerPixels;               ///< the ChArUco corners of the pose
    /// The board's normal in the camera frame (pointing out of the printed side).
    cv::Vec3d normalInCamera() const;
};

/// The printed side's normal, in the camera frame, of a board at rotation `rvec` (Rodrigues).
cv::Vec3d boardNormalInCamera(const cv::Vec3d& rvec);

/// The largest RMS fit a pose may have on a camera whose corners scatter by `noisePx` (a still
/// plate's fit, or else the calibration's residual): four times that, at least 0.6 px; 1 px when
/// nothing is known. (A good view fits near the camera's own noise; one fitting far worse is a
/// wrong calibration, board file or corner.)
double reprojectionLimitPx(std::optional<double> noisePx);

/// The camera's corner noise shown by poses of a still plate: the median of their fits (px RMS);
/// 0 for none.
double cornerNoisePx(const std::vector<PlateObservation>& stillPoses);

/// ChArUco pose of the plate: markers, interpolated corners, board pose, and its quality.
class PlateDetector {
  public:
    PlateDetector(const PlateBoard& board, const CameraCalibration& camera);

    /// Looks for the board in `image` (8-bit gray or BGR).
    PlateObservation detect(const cv::Mat& image) const;
    /// The fast path: tracks the ChArUco corners from where `previous` puts them (sub-pixel
    /// refinement and the previous pose as the extrinsic guess, no marker search); if tracking
    /// fails, searches markers in a window around the board, then in the whole frame.
    PlateObservation detect(const cv::Mat& image, const PlateObservation& previous) const;
    /// The board normal (camera frame) a fresh search should prefer: a planar target has two
    /// poses that fit its corners almost equally when it is small in the image or seen
    /// face-on, and the one nearer the plate's last known or level orientation is the plate.
    void setExpectedNormal(const std::optional<cv::Vec3d>& normalInCamera) {
        expectedNormal_ = normalInCamera;
    }
    /// The camera's corner noise measured on a still plate (px RMS fit), which sets the fit a
    /// pose may have (reprojectionLimitPx) in place of the calibration's residual.
    void setCornerNoisePx(double noisePx) { maxReprojectionPx_ = reprojectionLimitPx(noisePx); }
    /// The largest RMS fit a pose may have now.
    double maxReprojectionPx() const { return maxReprojectionPx_; }
    /// Where the ball was last seen (centre and radius, px): corners whose refinement window
    /// would reach its outline are left out of the pose, since its edge pulls their fit.
    void setBallToAvoid(const std::optional<cv::Vec3d>& centreAndRadiusPx) {
        ballToAvoid_ = centreAndRadiusPx;
    }

  private:
    // Of the two planar solutions (IPPE) for these points, the one to keep, refined.
    bool solvePlanar(const std::vector<cv::Point3f>& objectPoints,
                     const std::vector<cv::Point2f>& imagePoints, cv::Vec3d* rvec, cv::Vec3d* tvec,
                     double* errorPx) const;
    PlateObservation detectIn(const cv::Mat& gray, const cv::Rect& window) const;
    PlateObservation track(const cv::Mat& gray, const PlateObservation& previous) const;
    PlateObservation poseFromMarkers(const std::vector<std::vector<cv::Point2f>>& markerCorners,
                                     const std::vector<int>& markerIds, PlateObservation out) const;
    // Drops corners refined far from where the markers' pose puts them (see the .cpp).
    void dropDriftedCorners(const std::vector<std::vector<cv::Point2f>>& markerCorners,
                            const std::vector<int>& markerIds, std::vector<cv::Point2f>& corners,
                            std::vector<int>& ids) const;
    // How many pixels a board square spans, on average, judged by the markers found.
    double squarePx(const std::vector<std::vector<cv::Point2f>>& markerCorners) const;
    // The white margin between a marker and its square's edge, for squares of `squarePx`.
    double marginPx(double squarePx) const;
    // Leaves out the corners within `windowPx` of the ball's outline, if enough others remain.
    void dropCornersByTheBall(std::vector<cv::Point2f>& corners, std::vector<int>& ids,
                              double windowPx, int minimum) const;
    // The board points of the ChArUco corners `ids`.
    std::vector<cv::Point3f> cornerObjectPoints(const std::vector<int>& ids) const;
    // How far each image point lies from where the pose projects its board point, in pixels.
    std::vector<double> residualsPx(const std::vector<cv::Point3f>& objectPoints,
                                    const std::vector<cv::Point2f>& imagePoints,
                                    const cv::Vec3d& rvec, const cv::Vec3d& tvec) const;

    PlateBoard board_;
    CameraCalibration camera_;
    cv::Ptr<cv::aruco::CharucoBoard> charuco_;
    std::optional<cv::Vec3d> expectedNormal_;
    std::optional<cv::Vec3d> ballToAvoid_;
    double maxReprojectionPx_;
    double cornerAreaM2_;  // the whole board's corners span this (convex hull, board plane)
    double markerAreaM2_;  // and its markers' corners this
    // The share of the board's corner (or marker) area that `objectPoints` span.
    double coverageOf(const std::vector<cv::Point3f>& objectPoints, bool markers) const;
};

}  // namespace ballplate::vision
