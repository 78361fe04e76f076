#pragma once

#include "ballplate/control/pid_gains.hpp"

namespace ballplate::tuning {

/// A closed loop shaped like s² + 2ζω·s + ω²: what pole placement on the ball's double
/// integrator (p̈ = b·θ) asks of a PD loop with Kp = ω²/b, Kd = 2ζω/b.
struct SecondOrderDesign {
    double dampingRatio = 0.7;
    double naturalFrequencyRadPerS = 3.0;

    /// The step's overshoot in % of the step (0 from ζ ≥ 1 on).
    double overshootPct() const;
    /// The last time the step response is outside ±5 % of the step (the 5 mm band of a 10 cm
    /// step), in seconds.
    double settlingS() const;
    /// Kp and Kd for a ball rolling with `rollingAccelerationMps2` per radian of tilt.
    control::PidGains gains(double rollingAccelerationMps2, double derivativeFilterS) const;
};

/// The damping ratio whose step overshoots by `overshootPct` (≥ 0; 0 gives ζ = 1).
double dampingRatioForOvershoot(double overshootPct);

/// The design with damping `dampingRatio` that settles in `settlingS`.
SecondOrderDesign designForSettling(double dampingRatio, double settlingS);

}  // namespace ballplate::tuning
