#include "ballplate/twin/rendered_eye.hpp"

namespace ballplate::twin {
namespace {

vision::BallDetectorSettings ballSettings(double ballRadiusM) {
    vision::BallDetectorSettings s;
    s.ballRadiusM = ballRadiusM;
    return s;
}

// The twin's camera hangs this far above the level plate.
constexpr double kCameraAbovePlateM = 0.5;

}  // namespace

RenderedEye::RenderedEye(const vision::PlateBoard& board, const vision::CameraCalibration& camera,
                         double plateNeutralHeightM, double ballRadiusM)
    : renderer_(camera, CameraPose::lookingDown(kCameraAbovePlateM, plateNeutralHeightM), board),
      plates_(board, camera),
      balls_(board, camera, ballSettings(ballRadiusM)),
      ballRadiusM_(ballRadiusM) {}

control::BallMeasurement RenderedEye::look(const DigitalTwin& twin) {
    const cv::Mat image =
        twin.ballOnPlate()
            ? renderer_.render(twin.platePose(), {twin.ball().xM, twin.ball().yM}, ballRadiusM_)
            : renderer_.render(twin.platePose());
    // A hidden or implausible plate keeps its last good pose for a moment, so the ball can
    // still be placed; after that the frame has no plate and so no ball.
    const vision::PlateObservation seen =
        lastPlate_.found ? plates_.detect(image, lastPlate_) : plates_.detect(image);
    const vision::TrackedPlate plate = tracker_.update(seen, twin.timeS());
    lastPlate_ =
        plate.state == vision::TrackedPlate::State::Fresh ? seen : vision::PlateObservation{};
    vision::PlateObservation usable = plate.pose;
    usable.found = plate.usable();
    const vision::BallObservation ball = balls_.detect(image, usable, lastBallPx_);
    control::BallMeasurement m;
    m.seen = ball.found;
    if (ball.found) {
        m.xM = ball.plateM.x;
        m.yM = ball.plateM.y;
        lastBallPx_ = ball.imageCentre;
    } else {
        lastBallPx_.reset();
    }
    return m;
}

}  // namespace ballplate::twin
