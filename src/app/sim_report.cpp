#include "sim_report.hpp"

#include <fstream>
#include <iomanip>

#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"

namespace ballplate::app {
namespace {

nlohmann::json optional(const std::optional<double>& value) {
    return value ? nlohmann::json(*value) : nlohmann::json();
}

}  // namespace

nlohmann::json metricsJson(const twin::Scenario& scenario, const control::ControllerGains& gains,
                           const twin::SimRun& run, const twin::RunMetrics& m) {
    return {{"scenario", scenario.name},
            {"seed", scenario.seed},
            {"gains",
             {{"kp_deg_per_cm", gains.x.kpDegPerCm()},
              {"ki_deg_per_cm_s", gains.x.kiDegPerCmS()},
              {"kd_deg_s_per_cm", gains.x.kdDegSPerCm()}}},
            {"settling_s", optional(m.settlingS)},
            {"overshoot_pct", optional(m.overshootPct)},
            {"rms_mm", optional(m.rmsMm)},
            {"max_tilt_deg", m.maxTiltDeg},
            {"fell", m.fell},
            {"fell_at_s", optional(m.fellAtS)},
            {"control_steps", run.controlSteps},
            {"ik_failures", run.ikFailures}};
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
