#include "ballplate/kinematics/reachable_tilt.hpp"

#include <cmath>
#include <sstream>

#include "ballplate/common/units.hpp"

namespace ballplate::kinematics {

ReachableTilt::ReachableTilt(const RigGeometry& geometry, const ServoMap& servos,
                             double tiltLimitRad, double heightM)
    : geometry_(geometry), servos_(servos), tiltLimitRad_(tiltLimitRad), heightM_(heightM) {}

Result<IkSolution> ReachableTilt::solve(const Tilt& tilt) const {
    if (!(tiltFromLevelRad(tilt) <= tiltLimitRad_)) {
        std::ostringstream reason;
        reason << "tilt (" << radToDeg(tilt.alphaRad) << ", " << radToDeg(tilt.betaRad)
               << ") deg is " << radToDeg(tiltFromLevelRad(tilt))
               << " deg from level, past the limit of " << radToDeg(tiltLimitRad_) << " deg";
        return Result<IkSolution>::failure(reason.str());
    }
    Result<IkSolution> ik = solveExactIk(geometry_, tilt, heightM_);
    if (!ik)
        return ik;
    const Result<std::array<double, 3>> pulses = servos_.pulsesUsFor(ik.value().servoRad);
    if (!pulses)
        return Result<IkSolution>::failure(pulses.error());
    return ik;
}

double ReachableTilt::maxTiltRad(double directionRad) const {
    const double c = std::cos(directionRad);
    const double s = std::sin(directionRad);
    auto along = [&](double magnitude) { return Tilt{magnitude * c, magnitude * s}; };
    double inside = 0.0;
    // Off an axis the angle from level is a little less than the magnitude (20°, 20° is 28°
    // from level), so the ray is searched to twice the limit; under 90° it stays monotonic.
    double outside = std::min(2.0 * tiltLimitRad_ + 1e-9, 1.5);
    if (!reachable(along(inside)))
        return 0.0;
    if (reachable(along(outside)))
        return outside;
    // The set is star-shaped about level, so bisection along the ray finds its edge.
    while (outside - inside > 1e-6) {
        const double middle = 0.5 * (inside + outside);
        (reachable(along(middle)) ? inside : outside) = middle;
    }
    return inside;
}

Tilt ReachableTilt::clamp(const Tilt& tilt) const {
    if (!std::isfinite(tilt.alphaRad) || !std::isfinite(tilt.betaRad))
        return Tilt{};
    if (reachable(tilt))
        return tilt;
    const double magnitude = std::hypot(tilt.alphaRad, tilt.betaRad);
    const double direction = std::atan2(tilt.betaRad, tilt.alphaRad);
    const double limited = std::min(magnitude, maxTiltRad(direction));
    return {limited * std::cos(direction), limited * std::sin(direction)};
}

}  // namespace ballplate::kinematics
