#include "ballplate/twin/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ballplate/common/units.hpp"

namespace ballplate::twin {
namespace {

double errorM(const SimSample& s) {
    return std::hypot(s.ball.xM - s.setpoint.xM, s.ball.yM - s.setpoint.yM);
}

std::optional<double> worstOver(const SimRun& run, double fromS) {
    std::optional<double> worst;
    for (const auto& s : run.samples) {
        if (s.timeS >= fromS)
            worst = std::max(worst.value_or(0.0), 1000.0 * errorM(s));
    }
    return worst;
}

std::optional<double> rmsOver(const SimRun& run, double fromS) {
    double sum = 0.0;
    int count = 0;
    for (const auto& s : run.samples) {
        if (s.timeS < fromS)
            continue;
        sum += errorM(s) * errorM(s);
        ++count;
    }
    if (count == 0)
        return std::nullopt;
    return 1000.0 * std::sqrt(sum / count);
}

}  // namespace

RunMetrics computeMetrics(const SimRun& run, const Scenario& scenario) {
    RunMetrics m;
    m.fell = run.fellAtS.has_value();
    m.fellAtS = run.fellAtS;
    for (const auto& s : run.samples)
        m.maxTiltDeg =
            std::max(m.maxTiltDeg, radToDeg(kinematics::tiltFromLevelRad(s.commandTilt)));
    if (run.samples.empty() || m.fell)
        return m;

    if (!scenario.sequence.empty())
        return m;  // a sequence is judged target by target (SimRun::sequence)
    if (scenario.trajectory) {
        const double fromS = scenario.trajectory->startS + scenario.trajectory->spec.periodS;
        m.rmsMm = rmsOver(run, fromS);
        m.worstMm = worstOver(run, fromS);
        return m;
    }

    const double eventS = scenario.lastEventS();
    const control::Setpoint final = scenario.setpointAt(scenario.durationS);
    std::optional<SimSample> atEvent;
    double lastOutsideS = eventS;
    for (const auto& s : run.samples) {
        if (s.timeS < eventS)
            continue;
        if (!atEvent)
            atEvent = s;
        if (std::hypot(s.ball.xM - final.xM, s.ball.yM - final.yM) > kSettlingBandM) {
            lastOutsideS = s.timeS;
        }
    }
    if (!atEvent)
        return m;
    if (lastOutsideS < run.samples.back().timeS)
        m.settlingS = lastOutsideS - eventS;

    const double stepX = final.xM - atEvent->ball.xM;
    const double stepY = final.yM - atEvent->ball.yM;
    const double stepM = std::hypot(stepX, stepY);
    // Overshoot belongs to a step of the setpoint (or the start), never to a push.
    double lastPushS = -1.0;
    for (const auto& push : scenario.pushes)
        lastPushS = std::max(lastPushS, push.timeS);
    if (stepM > 0.001 && lastPushS < eventS) {
        double beyond = 0.0;
        for (const auto& s : run.samples) {
            if (s.timeS < eventS)
                continue;
            const double along =
                ((s.ball.xM - final.xM) * stepX + (s.ball.yM - final.yM) * stepY) / stepM;
            beyond = std::max(beyond, along);
        }
        m.overshootPct = 100.0 * beyond / stepM;
    }
    m.rmsMm = rmsOver(run, 0.5 * (eventS + scenario.durationS));
    m.worstMm = worstOver(run, 0.5 * (eventS + scenario.durationS));
    return m;
}

double rmsFromPathM(const SimRun& run, const control::TrajectorySpec& spec, double fromS) {
    double sum = 0.0;
    int n = 0;
    for (const SimSample& s : run.samples) {
        if (s.timeS < fromS)
            continue;
        const control::Setpoint p = control::trajectorySetpoint(spec, s.timeS);
        sum += std::pow(s.ball.xM - p.xM, 2) + std::pow(s.ball.yM - p.yM, 2);
        ++n;
    }
    return n == 0 ? 0.0 : std::sqrt(sum / n);
}

LapErrorSplit splitLapError(const SimRun& run, const control::TrajectorySpec& spec, double fromS,
                            int bins) {
    LapErrorSplit split;
    const double lapS = spec.periodS;
    if (!(lapS > 0.0) || bins < 1)
        return split;
    struct Error {
        int bin;
        double xM, yM;
    };
    std::vector<Error> errors;
    std::vector<double> meanX(bins, 0.0), meanY(bins, 0.0), count(bins, 0.0);
    double lastS = fromS;
    for (const SimSample& s : run.samples) {
        if (s.timeS < fromS)
            continue;
        const control::Setpoint p = control::trajectorySetpoint(spec, s.timeS);
        const double phase = std::fmod(s.timeS, lapS) / lapS;
        const int bin = std::min(bins - 1, static_cast<int>(phase * bins));
        errors.push_back({bin, s.ball.xM - p.xM, s.ball.yM - p.yM});
        meanX[bin] += errors.back().xM;
        meanY[bin] += errors.back().yM;
        count[bin] += 1.0;
        lastS = s.timeS;
    }
    split.laps = static_cast<int>(std::floor((lastS - fromS) / lapS + 1e-9));
    if (errors.empty() || split.laps < 2)
        return split;
    for (int b = 0; b < bins; ++b) {
        if (count[b] > 0.0) {
            meanX[b] /= count[b];
            meanY[b] /= count[b];
        }
    }
    double repeating = 0.0, varying = 0.0;
    for (const Error& e : errors) {
        repeating += meanX[e.bin] * meanX[e.bin] + meanY[e.bin] * meanY[e.bin];
        varying += std::pow(e.xM - meanX[e.bin], 2) + std::pow(e.yM - meanY[e.bin], 2);
    }
    const double n = static_cast<double>(errors.size()), laps = split.laps;
    // Each point's mean over L laps keeps 1/L of the varying part's square and the spread about
    // it is short of that much: undo both (laps taken as independent draws of what varies).
    const double varyingSq = varying / n * laps / (laps - 1.0);
    split.varyingM = std::sqrt(varyingSq);
    split.repeatingM = std::sqrt(std::max(0.0, repeating / n - varyingSq / laps));
    return split;
}

}  // namespace ballplate::twin
