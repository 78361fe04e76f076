#include "ballplate/vision/frame_tracker.hpp"

namespace ballplate::vision {
namespace {

PlateTrackerSettings trackerSettings(const PlateBoard& board) {
    PlateTrackerSettings settings;
    settings.plateCentreInBoardM = {board.plateCentreInBoardM.x, board.plateCentreInBoardM.y, 0.0};
    return settings;
}

}  // namespace

FrameTracker::FrameTracker(const PlateBoard& board, const CameraCalibration& camera,
                           const BallDetectorSettings& ball)
    : board_(board),
      camera_(camera),
      ballSettings_(ball),
      plates_(board, camera),
      balls_(board, camera, ball),
      tracker_(trackerSettings(board)) {}

PlateInFrame FrameTracker::plate(const cv::Mat& image, double timeS) {
    PlateInFrame out;
    plates_.setExpectedNormal(lastNormal_ ? lastNormal_ : levelNormal_);
    plates_.setBallToAvoid(lastBall_);
    out.seen = lastFresh_.found ? plates_.detect(image, lastFresh_) : plates_.detect(image);
    out.tracked = tracker_.update(out.seen, timeS);
    // A hidden or implausible plate keeps its last good pose for a moment, so the ball can still
    // be placed; only a fresh pose is tracked from.
    lastFresh_ = out.tracked.state == TrackedPlate::State::Fresh ? out.seen : PlateObservation{};
    if (lastFresh_.found)
        lastNormal_ = lastFresh_.normalInCamera();
    out.usable = out.tracked.pose;
    out.usable.found = out.tracked.usable();
    out.usable.markerPixels = out.seen.markerPixels;
    out.usable.cornerPixels = out.seen.cornerPixels;
    out.problem = out.tracked.usable() || out.seen.found ? out.tracked.rejected : out.seen.reason;
    return out;
}

BallObservation FrameTracker::ball(const cv::Mat& image, const PlateObservation& plate) {
    std::optional<cv::Point2d> predictedPx;
    if (lastBall_)
        predictedPx = cv::Point2d((*lastBall_)[0], (*lastBall_)[1]);
    const BallObservation ball = balls_.detect(image, plate, predictedPx);
    if (ball.found)
        lastBall_ = cv::Vec3d(ball.imageCentre.x, ball.imageCentre.y, ball.radiusPx);
    else
        lastBall_.reset();
    return ball;
}

void FrameTracker::setBallSettings(const BallDetectorSettings& ball) {
    ballSettings_ = ball;
    balls_ = BallDetector(board_, camera_, ballSettings_);
}

void FrameTracker::setCamera(const CameraCalibration& camera) {
    camera_ = camera;
    plates_ = PlateDetector(board_, camera_);
    balls_ = BallDetector(board_, camera_, ballSettings_);
    reset();
}

void FrameTracker::reset() {
    tracker_ = PlateTracker(trackerSettings(board_));
    lastFresh_ = {};
    lastNormal_.reset();
    lastBall_.reset();
}

}  // namespace ballplate::vision
