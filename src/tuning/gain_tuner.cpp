#include "ballplate/tuning/gain_tuner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/common/units.hpp"
#include "design_search.hpp"
#include "gain_search.hpp"

namespace ballplate::tuning {

std::string TuneRequest::validate() const {
    if (settlingS && (!std::isfinite(*settlingS) || *settlingS < 0.2 || *settlingS > 10.0))
        return "settling time must be 0.2..10 s";
    if (!std::isfinite(overshootPct) || overshootPct < 0.0 || overshootPct > 50.0)
        return "overshoot must be 0..50 %";
    if (auto problem = current.validate(); !problem.empty())
        return "gains in use: " + problem;
    return {};
}

const std::vector<std::uint64_t>& checkSeeds() {
    return kCheckSeeds;
}

control::ControllerGains modelledGains(const twin::TwinParams& twin,
                                       const SecondOrderDesign& design) {
    // A quarter frame smooths the frame-to-frame steps of the estimated rate without adding a
    // lag comparable to the frame itself; never under 20 ms, or a fast camera's noise reaches
    // the plate: at 60 fps a 4 ms filter held 0.62 mm where 20 ms held 0.46.
    const double filterS = std::clamp(0.25 / twin.cameraFps, 0.020, 0.05);
    const control::PidGains axis = design.gains(kRollingAccelerationMps2, filterS);
    // No integral: the estimator's bias term cancels a steady offset without the wind-up an
    // integrator has on large steps.
    control::EstimatorTuning estimator;
    estimator.actuationDelayS = twin.linkLatencyS + 0.5 / twin.pwmFrequencyHz + twin.servoResponseS;
    return {axis, axis, true, estimator};
}

control::ControllerGains pacedForServos(control::ControllerGains gains,
                                        const twin::TwinParams& twin) {
    // Near level a servo degree turns the plate about a degree.
    const double servosRadPerS = degToRad(twin.servoSpeedDegPerS);
    gains.tiltRateLimitRadPerS =
        std::min(gains.tiltRateLimitRadPerS.value_or(servosRadPerS), servosRadPerS);
    return gains;
}

control::ControllerGains withShorterPrediction(control::ControllerGains gains) {
    // The prediction covers the servos' lag as if it were a dead time, so it runs ahead of the
    // plate; where a planned step grazes the 5 mm band, predicting less settles it at the first
    // pass instead of the swing back (docs/tuning.md).
    gains.estimator.actuationDelayS *= 2.0 / 3.0;
    return gains;
}

TuneResult tuneController(const config::RigConfig& rig, const twin::TwinParams& twin,
                          const TuneRequest& request, const TuneProgress& progress) {
    TuneResult result = GainSearch(rig, twin, request, progress).run();
    std::ostringstream text;
    text.precision(3);
    const auto& gains = result.chosen.gains.x;
    if (result.met)
        text << "gains designed: Kp " << gains.kpDegPerCm() << " deg/cm, Kd " << gains.kdDegSPerCm()
             << " deg*s/cm; the step settles in " << result.measured.stepSettlingS.value_or(-1.0)
             << " s on unseen noise (" << result.twinRuns << " twin runs)";
    else
        text << "refused: " << result.refusal;
    common::logEvent(result.met ? common::LogLevel::Info : common::LogLevel::Warning, "tuning",
                     text.str());
    return result;
}

}  // namespace ballplate::tuning
