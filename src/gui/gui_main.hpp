#pragma once

#include <string>

#include "ballplate/config/rig_config.hpp"

namespace ballplate::gui {

/// Whether a window can be shown (a display, or a Qt platform chosen explicitly).
bool displayAvailable();
/// Runs the operator's window on the digital twin of `rig` (read from `rigFile`) until it is
/// closed; `twinSpeed` as in GuiOptions. Returns the exit code.
int runGui(int argc, char** argv, const config::RigConfig& rig, const std::string& rigFile,
           double twinSpeed, const std::string& twinFile = {});

}  // namespace ballplate::gui
