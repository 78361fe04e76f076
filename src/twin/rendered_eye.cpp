#include "ballplate/twin/rendered_eye.hpp"

namespace ballplate::twin {
namespace {

vision::BallDetectorSettings ballSettings(double ballRadiusM) {
    vision::BallDetectorSettings s;
    s.ballRadiusM = ballRadiusM;
    return s;
}

}  // namespace

RenderedEye::RenderedEye(const vision::PlateBoard& board, const vision::CameraCalibration& camera,
                         double plateNeutralHeightM, double ballRadiusM)
    : renderer_(camera, CameraPose::twinCamera(plateNeutralHeightM), board),
      eye_(board, camera, ballSettings(ballRadiusM)),
      ballRadiusM_(ballRadiusM) {}

control::BallMeasurement RenderedEye::look(const DigitalTwin& twin) {
    const cv::Mat image =
        twin.ballOnPlate()
            ? renderer_.render(twin.platePose(), {twin.ball().xM, twin.ball().yM}, ballRadiusM_)
            : renderer_.render(twin.platePose());
    const vision::PlateInFrame plate = eye_.plate(image, twin.timeS());
    const vision::BallObservation ball = eye_.ball(image, plate.usable);
    control::BallMeasurement m;
    m.seen = ball.found;
    if (ball.found) {
        m.xM = ball.plateM.x;
        m.yM = ball.plateM.y;
    }
    return m;
}

}  // namespace ballplate::twin
