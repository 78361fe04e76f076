#include "two_sided.hpp"

#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::commission::detail {
namespace {

Result<StillReading> approach(PlateProbe& probe, const std::array<double, 3>& pulsesUs,
                              double detourUs) {
    probe.command({pulsesUs[0] + detourUs, pulsesUs[1] + detourUs, pulsesUs[2] + detourUs});
    probe.still(kSettleS, 1);
    probe.command(pulsesUs);
    auto reading = probe.still(kSettleS, kStillFrames);
    if (reading && !reading.value().anglesKnown)
        return Result<StillReading>::failure(reading.value().anglesProblem);
    return reading;
}

}  // namespace

Result<TwoSidedReading> readBothSides(PlateProbe& probe, const std::array<double, 3>& pulsesUs) {
    const auto above = approach(probe, pulsesUs, kApproachUs);
    if (!above)
        return Result<TwoSidedReading>::failure(above.error());
    const auto below = approach(probe, pulsesUs, -kApproachUs);
    if (!below)
        return Result<TwoSidedReading>::failure(below.error());
    TwoSidedReading out;
    const StillReading& a = above.value();
    const StillReading& b = below.value();
    out.mean = a;
    out.mean.tilt = {0.5 * (a.tilt.alphaRad + b.tilt.alphaRad),
                     0.5 * (a.tilt.betaRad + b.tilt.betaRad)};
    out.mean.heightM = 0.5 * (a.heightM + b.heightM);
    out.mean.frames = a.frames + b.frames;
    out.mean.spreadDeg = std::max(a.spreadDeg, b.spreadDeg);
    for (int i = 0; i < 3; ++i) {
        out.mean.servoRad[i] = 0.5 * (a.servoRad[i] + b.servoRad[i]);
        out.playRad[i] = a.servoRad[i] - b.servoRad[i];
        out.pulsesUs[i] = probe.quantizedUs(pulsesUs[i]);
    }
    return Result<TwoSidedReading>::success(out);
}

Result<bool> establishHeightDatum(PlateProbe& probe, const config::RigConfig& rig) {
    const auto level = rig.servoMap().pulsesUsFor(rig.levelServoRad());
    if (!level)
        return Result<bool>::failure("the level pose: " + level.error());
    probe.command(level.value());
    const auto datum = probe.still(3 * kSettleS, 2 * kStillFrames, true);
    if (!datum)
        return Result<bool>::failure(datum.error());
    return Result<bool>::success(true);
}

Result<bool> ensureHeightDatum(PlateProbe& probe, const config::RigConfig& rig) {
    return probe.hasHeightDatum() ? Result<bool>::success(true) : establishHeightDatum(probe, rig);
}

}  // namespace ballplate::commission::detail
