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
                         double plateNeutralHeightM, double ballRadiusM, double imageNoiseLevels,
                         std::uint64_t seed)
    : renderer_(camera, CameraPose::twinCamera(plateNeutralHeightM), board),
      eye_(board, camera, ballSettings(ballRadiusM)),
      level_(levelSeenFrom(renderer_.pose())),
      ballRadiusM_(ballRadiusM),
      imageNoiseLevels_(imageNoiseLevels),
      seed_(seed) {}

control::BallMeasurement RenderedEye::look(const DigitalTwin& twin) {
    const cv::Mat clean =
        twin.ballOnPlate()
            ? renderer_.render(twin.platePose(), {twin.ball().xM, twin.ball().yM}, ballRadiusM_)
            : renderer_.render(twin.platePose());
    ExposureOptions exposure;
    exposure.noiseLevels = imageNoiseLevels_;
    // A fresh noise image per frame, the same for the same seed and frame.
    exposure.seed = static_cast<unsigned>(seed_ * 1000003u + frameIndex_++);
    const cv::Mat image = imageNoiseLevels_ > 0.0 ? expose(clean, exposure) : clean;
    const vision::PlateInFrame plate = eye_.plate(image, twin.timeS());
    const vision::BallObservation ball = eye_.ball(image, plate.usable);
    control::BallMeasurement m;
    if (plate.tracked.state == vision::TrackedPlate::State::Fresh)
        m.plateTilt = level_.tiltOf(plate.usable);
    m.seen = ball.found;
    if (ball.found) {
        m.xM = ball.plateM.x;
        m.yM = ball.plateM.y;
    }
    return m;
}

}  // namespace ballplate::twin
