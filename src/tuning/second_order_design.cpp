#include "ballplate/tuning/second_order_design.hpp"

#include <algorithm>
#include <cmath>

#include "ballplate/common/units.hpp"

namespace ballplate::tuning {
namespace {

constexpr double kBand = 0.05;  // 5 mm of a 10 cm step

// The unit step response of s² + 2ζs + 1 (ω = 1) at time t.
double unitResponse(double zeta, double t) {
    if (zeta < 1.0) {
        const double wd = std::sqrt(1.0 - zeta * zeta);
        return 1.0 - std::exp(-zeta * t) * (std::cos(wd * t) + zeta / wd * std::sin(wd * t));
    }
    if (zeta == 1.0)
        return 1.0 - std::exp(-t) * (1.0 + t);
    const double r = std::sqrt(zeta * zeta - 1.0);
    const double p1 = zeta - r, p2 = zeta + r;  // both poles, negated
    return 1.0 - (p2 * std::exp(-p1 * t) - p1 * std::exp(-p2 * t)) / (p2 - p1);
}

// Settling time at ω = 1: the last crossing out of the band, found on a fine grid (the
// closed forms for it are only envelopes).
double unitSettlingS(double zeta) {
    constexpr double kStepS = 0.001;
    const double horizon = 40.0 / std::min(zeta, 1.0 / zeta) + 40.0;
    double lastOutside = 0.0;
    for (double t = 0.0; t < horizon; t += kStepS) {
        if (std::abs(unitResponse(zeta, t) - 1.0) > kBand)
            lastOutside = t;
    }
    return lastOutside;
}

}  // namespace

double SecondOrderDesign::overshootPct() const {
    const double z = dampingRatio;
    if (z >= 1.0)
        return 0.0;
    return 100.0 * std::exp(-kPi * z / std::sqrt(1.0 - z * z));
}

double SecondOrderDesign::settlingS() const {
    return unitSettlingS(dampingRatio) / naturalFrequencyRadPerS;
}

control::PidGains SecondOrderDesign::gains(double rollingAccelerationMps2,
                                           double derivativeFilterS) const {
    const double w = naturalFrequencyRadPerS;
    return {w * w / rollingAccelerationMps2, 0.0, 2.0 * dampingRatio * w / rollingAccelerationMps2,
            derivativeFilterS};
}

double dampingRatioForOvershoot(double overshootPct) {
    if (!(overshootPct > 0.0))
        return 1.0;
    const double l = std::log(std::min(overshootPct, 99.0) / 100.0);
    return -l / std::sqrt(kPi * kPi + l * l);
}

SecondOrderDesign designForSettling(double dampingRatio, double settlingS) {
    return {dampingRatio, unitSettlingS(dampingRatio) / settlingS};
}

}  // namespace ballplate::tuning
