#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "ballplate/control/pid_gains.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"

namespace ballplate::app {

/// `value` as JSON, null when there is none.
nlohmann::json optionalJson(const std::optional<double>& value);

/// The metrics of one run as the JSON `ballplate sim` prints (null where a metric does not apply).
nlohmann::json metricsJson(const twin::Scenario& scenario, const control::ControllerGains& gains,
                           const twin::SimRun& run, const twin::RunMetrics& metrics);

/// Writes the run's samples as CSV: time, ball, setpoint, commanded and real tilt, pulses.
void writeRunCsv(const std::string& path, const twin::SimRun& run);

}  // namespace ballplate::app
