#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <random>

#include "ballplate/control/setpoint.hpp"
#include "ballplate/twin/digital_twin.hpp"

namespace ballplate::twin {

/// The camera and vision pipeline as a sensor: exposures at a fixed rate, each giving the ball's
/// plate position with Gaussian noise, available a fixed latency later. Deterministic per seed.
class CameraModel {
  public:
    CameraModel(const TwinParams& params, std::uint64_t seed);

    /// What an exposure sees; by default the true ball and the plate's true tilt plus Gaussian
    /// noise.
    using Eye = std::function<control::BallMeasurement(const DigitalTwin&)>;
    /// Sees through `eye` instead (e.g. rendered frames and the real vision pipeline).
    void setEye(Eye eye) { eye_ = std::move(eye); }

    /// The time of the next exposure.
    double nextExposureS() const { return nextExposureS_; }
    /// Takes the exposure due now from the twin's true state.
    void expose(const DigitalTwin& twin);
    /// The time the oldest pending measurement becomes available, if any.
    std::optional<double> nextAvailableS() const;
    /// Removes and returns the oldest pending measurement (call when it is available).
    control::BallMeasurement take();

  private:
    double intervalS_;
    double latencyS_;
    double nextExposureS_ = 0.0;
    long frameIndex_ = 0;
    std::mt19937_64 random_;
    std::mt19937_64 tiltRandom_;
    std::normal_distribution<double> noise_;
    std::normal_distribution<double> tiltNoise_;
    std::deque<control::BallMeasurement> pending_;
    Eye eye_;
};

}  // namespace ballplate::twin
