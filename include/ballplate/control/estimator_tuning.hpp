#pragma once

#include <string>

namespace ballplate::control {

/// The ball estimator's numbers a tuning chooses; they travel with the controller's gains.
struct EstimatorTuning {
    double actuationDelayS = 0.030;       ///< command sent → plate moved (link, PWM frame, servo)
    double accelerationNoiseMps2 = 0.1;   ///< unmodelled ball acceleration (white), 1σ
    double biasDriftMps2PerRootS = 0.05;  ///< how fast the plate's unknown offset may change

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;

    bool operator==(const EstimatorTuning&) const = default;
};

}  // namespace ballplate::control
