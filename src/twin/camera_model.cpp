#include "ballplate/twin/camera_model.hpp"

namespace ballplate::twin {

CameraModel::CameraModel(const TwinParams& params, std::uint64_t seed)
    : intervalS_(1.0 / params.cameraFps),
      latencyS_(params.cameraLatencyS),
      random_(seed),
      noise_(0.0, params.cameraNoiseM) {}

void CameraModel::expose(const DigitalTwin& twin) {
    control::BallMeasurement m;
    if (eye_) {
        m = eye_(twin);
    } else {
        m.seen = twin.ballOnPlate();
        m.xM = twin.ball().xM + noise_(random_);
        m.yM = twin.ball().yM + noise_(random_);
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
