#pragma once

#include <string>

namespace ballplate::config {

/// Finds a shipped data file such as "calib/rig.json": in $BALLPLATE_DATA_DIR, the working
/// directory, beside the executable's parent folder, then the source tree it was built from.
/// Returns the first existing path, or `relative` unchanged so the caller's error names it.
std::string findDataFile(const std::string& relative, const std::string& executablePath = "");

}  // namespace ballplate::config
