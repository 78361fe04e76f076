#include "ballplate/twin/metrics.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace ballplate::twin
