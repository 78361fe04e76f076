#pragma once

#include <string>

#include "ballplate/control/pid_gains.hpp"

namespace ballplate::pipeline {

/// The gains file's schema version this build reads and writes.
inline constexpr int kGainsFileSchemaVersion = 1;

/// Writes every controller value (both axes, the derivative filter and the estimator's
/// prediction delay and noise) as {"schema_version": 1, "gains": {…}, "note": "…"}, atomically.
void saveGainsFile(const std::string& path, const control::ControllerGains& gains,
                   const std::string& note = {});
/// Reads a gains file; throws config::ConfigError naming the file and field.
control::ControllerGains loadGainsFile(const std::string& path);
/// The note a gains file carries (what wrote it, for what); empty when none.
std::string gainsFileNote(const std::string& path);

}  // namespace ballplate::pipeline
