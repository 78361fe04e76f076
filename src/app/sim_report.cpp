#include "sim_report.hpp"

#include <algorithm>
#include <fstream>
#include <iomanip>

#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"

namespace ballplate::app {
namespace {

// Each target: when it started, how long the ball took to come within tolerance (entry), how
// long it then stayed (dwell), the whole time, and whether it was done or gave up.
nlohmann::json sequenceJson(const twin::Scenario& scenario, const twin::SimRun& run) {
    if (scenario.sequence.empty())
        return nlohmann::json();
    nlohmann::json targets = nlohmann::json::array();
    bool succeeded = run.sequenceFinished;
    for (std::size_t i = 0; i < run.sequence.size(); ++i) {
        const auto& r = run.sequence[i];
        const auto& t = scenario.sequence[i];
        succeeded = succeeded && r.doneS.has_value();
        nlohmann::json item = {{"target", i + 1},
                               {"kind", t.path ? "path" : "point"},
                               {"start_s", r.startS},
                               {"entry_s", nullptr},
                               {"dwell_s", nullptr},
                               {"total_s", r.doneS ? nlohmann::json(*r.doneS - r.startS) : nullptr},
                               {"done", r.doneS.has_value()},
                               {"timed_out", r.timedOut}};
        if (r.enteredS) {
            item["entry_s"] = *r.enteredS - r.startS;
            if (r.doneS)
                item["dwell_s"] = *r.doneS - *r.enteredS;
        }
        targets.push_back(item);
    }
    return {{"targets", targets},
            {"finished", run.sequenceFinished},
            {"succeeded", succeeded},
            {"targets_reached", std::count_if(run.sequence.begin(), run.sequence.end(),
                                              [](const auto& r) { return r.doneS.has_value(); })}};
}

}  // namespace

nlohmann::json optionalJson(const std::optional<double>& value) {
    return value ? nlohmann::json(*value) : nlohmann::json();
}

nlohmann::json metricsJson(const twin::Scenario& scenario, const control::ControllerGains& gains,
                           const twin::SimRun& run, const twin::RunMetrics& m) {
    return {{"scenario", scenario.name},
            {"seed", scenario.seed},
            {"gains",
             {{"kp_deg_per_cm", gains.x.kpDegPerCm()},
              {"ki_deg_per_cm_s", gains.x.kiDegPerCmS()},
              {"kd_deg_s_per_cm", gains.x.kdDegSPerCm()}}},
            {"settling_s", optionalJson(m.settlingS)},
            {"overshoot_pct", optionalJson(m.overshootPct)},
            {"rms_mm", optionalJson(m.rmsMm)},
            {"worst_mm", optionalJson(m.worstMm)},
            {"max_tilt_deg", m.maxTiltDeg},
            {"fell", m.fell},
            {"fell_at_s", optionalJson(m.fellAtS)},
            {"control_steps", run.controlSteps},
            {"ik_failures", run.ikFailures},
            {"sequence", sequenceJson(scenario, run)}};
}

void writeRunCsv(const std::string& path, const twin::SimRun& run) {
    std::ofstream out(path);
    if (!out)
        throw config::ConfigError(path + ": cannot write CSV");
    out << "time_s,ball_x_m,ball_y_m,setpoint_x_m,setpoint_y_m,command_alpha_deg,"
           "command_beta_deg,plate_alpha_deg,plate_beta_deg,pulse1_us,pulse2_us,pulse3_us\n";
    out << std::setprecision(7);
    for (const auto& s : run.samples) {
        out << s.timeS << ',' << s.ball.xM << ',' << s.ball.yM << ',' << s.setpoint.xM << ','
            << s.setpoint.yM << ',' << radToDeg(s.commandTilt.alphaRad) << ','
            << radToDeg(s.commandTilt.betaRad) << ',' << radToDeg(s.plateTilt.alphaRad) << ','
            << radToDeg(s.plateTilt.betaRad) << ',' << s.pulsesUs[0] << ',' << s.pulsesUs[1] << ','
            << s.pulsesUs[2] << '\n';
    }
    if (!out)
        throw config::ConfigError(path + ": write failed");
}

}  // namespace ballplate::app
