#include "ballplate/twin/camera_model.hpp"

#include "ballplate/common/units.hpp"

namespace ballplate::twin {
namespace {

// One frame's error in the plate's tilt: the independent frames' plate normal is 0.06° off at
// the median and 0.25° at p95 (docs/vision.md), about a Rayleigh of 0.1° per angle.
constexpr double kTiltNoiseDeg = 0.1;
// The tilt's noise is drawn apart from the ball's, so the ball's stays what the seed gave it.
constexpr std::uint64_t kTiltNoiseStream = 0x9e3779b97f4a7c15ull;

}  // namespace

CameraModel::CameraModel(const TwinParams& params, std::uint64_t seed)
    : intervalS_(1.0 / params.cameraFps),
      latencyS_(params.cameraLatencyS),
      random_(seed),
      tiltRandom_(seed ^ kTiltNoiseStream),
      noise_(0.0, params.cameraNoiseM),
      tiltNoise_(0.0, degToRad(kTiltNoiseDeg)) {}

void CameraModel::expose(const DigitalTwin& twin) {
    control::BallMeasurement m;
    if (eye_) {
        m = eye_(twin);
    } else {
        m.seen = twin.ballOnPlate();
        m.xM = twin.ball().xM + noise_(random_);
        m.yM = twin.ball().yM + noise_(random_);
        const double alphaRad = twin.platePose().alphaRad + tiltNoise_(tiltRandom_);
        m.plateTilt =
            kinematics::Tilt{alphaRad, twin.platePose().betaRad + tiltNoise_(tiltRandom_)};
    }
    m.timeS = twin.timeS();
    pending_.push_back(m);
    ++frameIndex_;
    nextExposureS_ = frameIndex_ * intervalS_;  // no drift from repeated addition
}

std::optional<double> CameraModel::nextAvailableS() const {
    if (pending_.empty())
        return std::nullopt;
    return pending_.front().timeS + latencyS_;
}

control::BallMeasurement CameraModel::take() {
    control::BallMeasurement m = pending_.front();
    pending_.pop_front();
    return m;
}

}  // namespace ballplate::twin
