#include "ballplate/commission/timing.hpp"

#include <cmath>
#include <optional>
#include <vector>

#include "ballplate/common/units.hpp"
#include "two_sided.hpp"

namespace ballplate::commission {
namespace {

// The part of a step between these shares of its travel is the servo slewing at full speed.
constexpr double kRampFrom = 0.15;
constexpr double kRampTo = 0.85;
constexpr double kWatchS = 0.5;
constexpr int kMinRampFrames = 6;
constexpr double kMovedShare = 0.5;

struct RampPoint {
    int step;              // which step the frame caught
    double sinceCommandS;  // on the chosen clock
    double progress;       // share of the step's travel, 0 at the start, 1 at the end
};

// progress = slope·(t − onset of its step): one slope for all steps, an onset per step (each
// step waits a different part of a PWM frame, and pooling the steps would flatten the slope).
struct Line {
    double onsetS;  // mean over the steps
    double slopePerS;
};

std::optional<Line> fitRamps(const std::vector<RampPoint>& points, int steps) {
    std::vector<double> sumT(steps), sumP(steps), count(steps);
    for (const RampPoint& p : points) {
        sumT[p.step] += p.sinceCommandS;
        sumP[p.step] += p.progress;
        count[p.step] += 1.0;
    }
    double stp = 0.0, stt = 0.0;
    for (const RampPoint& p : points) {
        const double dt = p.sinceCommandS - sumT[p.step] / count[p.step];
        stp += dt * (p.progress - sumP[p.step] / count[p.step]);
        stt += dt * dt;
    }
    if (stt <= 0.0 || stp <= 0.0)
        return std::nullopt;
    const double slope = stp / stt;
    double onsetSum = 0.0;
    int onsets = 0;
    for (int s = 0; s < steps; ++s) {
        if (count[s] == 0.0)
            continue;
        onsetSum += sumT[s] / count[s] - sumP[s] / count[s] / slope;
        ++onsets;
    }
    return Line{onsetSum / onsets, slope};
}

}  // namespace

Result<RigTiming> measureTiming(PlateProbe& probe, const config::RigConfig& rig, double roundTripS,
                                double stepDeg, int repeats) {
    const kinematics::ServoAngles level = rig.levelServoRad();
    std::vector<RampPoint> byExposure, byArrival;
    std::vector<double> exposures;
    std::vector<double> latencies;
    RigTiming out;
    if (const auto datum = detail::ensureHeightDatum(probe, rig); !datum)
        return Result<RigTiming>::failure(datum.error());
    const double stepRad = degToRad(stepDeg);
    probe.planWork(3 * 2 * repeats);  // a ramp each way per servo, `repeats` times
    for (int leg = 0; leg < 3; ++leg) {
        for (int k = 0; k < 2 * repeats; ++k, probe.unitDone()) {
            const double from = k % 2 == 0 ? -stepRad : stepRad;
            kinematics::ServoAngles start = level, end = level;
            start[leg] += from;
            end[leg] -= from;
            const auto startPulses = rig.servoMap().pulsesUsFor(start);
            const auto endPulses = rig.servoMap().pulsesUsFor(end);
            if (!startPulses || !endPulses)
                return Result<RigTiming>::failure("the timing step is out of range: " +
                                                  (startPulses ? endPulses : startPulses).error());
            probe.command(startPulses.value());
            const auto rest = probe.still(2 * detail::kSettleS, 3);
            if (!rest || !rest.value().anglesKnown)
                return Result<RigTiming>::failure(rest ? rest.value().anglesProblem : rest.error());
            probe.command(endPulses.value());
            const double commandS = probe.commandedAtS();
            const double startRad = rest.value().servoRad[leg];
            const double travelRad = end[leg] - startRad;
            double lastProgress = 0.0;
            while (probe.nowS() < commandS + kWatchS) {
                const PlateReading r = probe.next();
                if (r.feedEnded)
                    return Result<RigTiming>::failure(r.problem);
                exposures.push_back(r.exposureS);
                latencies.push_back(r.availableS - r.exposureS);
                if (!r.anglesKnown)
                    continue;
                const double progress = (r.servoRad[leg] - startRad) / travelRad;
                lastProgress = progress;
                if (progress > kRampFrom && progress < kRampTo) {
                    byExposure.push_back({out.steps, r.exposureS - commandS, progress});
                    byArrival.push_back({out.steps, r.availableS - commandS, progress});
                }
            }
            ++out.steps;
            // A servo that barely moves would only feed the fits noise.
            if (lastProgress < kMovedShare) {
                return Result<RigTiming>::failure(
                    "servo " + std::to_string(leg + 1) + " went " +
                    std::to_string(static_cast<int>(std::lround(100.0 * lastProgress))) +
                    " % of its step: the plate did not move as commanded");
            }
        }
    }
    out.rampFrames = static_cast<int>(byExposure.size());
    if (out.rampFrames < kMinRampFrames) {
        return Result<RigTiming>::failure(
            "the camera caught only " + std::to_string(out.rampFrames) +
            " frames while a servo moved: too slow a camera, or the plate did not move");
    }
    // Frame timing from consecutive exposures within each watch (gaps between steps excluded).
    std::vector<double> intervals;
    for (std::size_t i = 1; i < exposures.size(); ++i) {
        const double dt = exposures[i] - exposures[i - 1];
        if (dt > 0.0 && dt < 0.5)
            intervals.push_back(dt);
    }
    double sum = 0.0, squares = 0.0;
    for (double dt : intervals)
        sum += dt;
    out.frameIntervalS = sum / static_cast<double>(intervals.size());
    for (double dt : intervals)
        squares += (dt - out.frameIntervalS) * (dt - out.frameIntervalS);
    out.frameJitterS = std::sqrt(squares / static_cast<double>(intervals.size()));

    double latencySum = 0.0;
    for (double l : latencies)
        latencySum += l;
    const double stampedLatencyS = latencySum / static_cast<double>(latencies.size());
    // A camera without stamps gets them at arrival: no latency between the two at all.
    out.fromFrameTimestamps = stampedLatencyS > 1e-4;
    const auto arrival = fitRamps(byArrival, out.steps);
    const auto exposure = fitRamps(byExposure, out.steps);
    if (!arrival || !exposure)
        return Result<RigTiming>::failure("no step caught the servo on its way twice");
    out.endToEndS = arrival->onsetS;
    out.slewDegPerS = radToDeg(stepRad * 2.0) * arrival->slopePerS;
    if (out.fromFrameTimestamps) {
        out.cameraLatencyS = stampedLatencyS;
        out.actuatorDeadTimeS = exposure->onsetS;
    } else {
        out.actuatorDeadTimeS = 0.5 * roundTripS + 0.5 / rig.pwmFrequencyHz;
        out.cameraLatencyS = out.endToEndS - out.actuatorDeadTimeS;
    }
    return Result<RigTiming>::success(out);
}

}  // namespace ballplate::commission
