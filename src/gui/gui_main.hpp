#pragma once

namespace ballplate::gui {

/// Whether a window can be shown (a display, or a Qt platform chosen explicitly).
bool displayAvailable();
/// Runs the operator's window on the digital twin until it is closed; `twinSpeed` as in
/// GuiOptions. Returns the exit code.
int runGui(int argc, char** argv, double twinSpeed);

}  // namespace ballplate::gui
