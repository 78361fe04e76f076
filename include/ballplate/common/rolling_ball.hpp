#pragma once

#include "ballplate/common/units.hpp"

namespace ballplate {

/// m / (m + I/r²) for a hollow ball (I = 2/3·m·r²): the share of g·sin θ that rolls it.
inline constexpr double kHollowBallRollingFraction = 3.0 / 5.0;

/// The ball's acceleration along the plate per unit sin θ (a hollow ball: p̈ = 3/5·g·sin θ).
inline constexpr double kRollingAccelerationMps2 = kHollowBallRollingFraction * kGravityMps2;

}  // namespace ballplate
