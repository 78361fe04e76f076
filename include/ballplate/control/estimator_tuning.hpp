#pragma once

#include <string>

namespace ballplate::control {

/// The ball estimator's numbers a tuning chooses; they travel with the controller's gains.
struct EstimatorTuning {
    double actuationDelayS = 0.030;      ///< command sent → plate moved (link, PWM frame, servo)
    double accelerationNoiseMps2 = 0.1;  ///< unmodelled ball acceleration (white), 1σ
    /// How fast the plate's unknown offset may change. Gear play and dead band the rig file
    /// does not know make an offset that flips with each turn, which a slow drift follows too
    /// late: at 0.05 the default gains left 10 of 30 drawn rigs unsettled after 8 s, at 0.14
    /// two (holding 0.53 mm on the default twin instead of 0.36; docs/tuning.md).
    double biasDriftMps2PerRootS = 0.14;
    /// The share of that drift while the ball is held at a point (BallController's hold): a
    /// held ball's offset changes slowly, and a fast drift turns camera noise into tilt
    /// (0.48 mm RMS held on the default twin at 1, 0.30 at 0.05; docs/control.md).
    double heldBiasDriftShare = 0.05;

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;

    bool operator==(const EstimatorTuning&) const = default;
};

}  // namespace ballplate::control
