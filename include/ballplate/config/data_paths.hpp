#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ballplate::config {

/// The folders searched for shipped data ("calib/rig.json", "assets/…", "firmware/…"), in
/// order: $BALLPLATE_DATA_DIR, the user's data folder, then the program's own data: the source
/// and build trees when it runs from its build folder, `<prefix>/share/ballplate` when installed.
std::vector<std::filesystem::path> dataRoots();

/// The firmware image the program ships, as a name for findDataFile.
inline constexpr const char* kShippedFirmwareHex = "firmware/ballplate_firmware.hex";

/// The first existing `root/relative` over dataRoots(), or `relative` unchanged so the caller's
/// error names it.
std::string findDataFile(const std::string& relative);

/// The operator's manual (README.md): the source tree's when running from the build folder,
/// else the installed copy in share/doc/ballplate; empty if neither is there.
std::string findManual();

/// The user's settings folder: $XDG_CONFIG_HOME/ballplate (by default ~/.config/ballplate).
std::filesystem::path userConfigDir();

/// The user's files (calibrations, rig file copies, profiles, recordings):
/// $XDG_DATA_HOME/ballplate (by default ~/.local/share/ballplate).
std::filesystem::path userDataDir();

/// The user's state folder, where the session logs go: $XDG_STATE_HOME/ballplate (by default
/// ~/.local/state/ballplate).
std::filesystem::path userStateDir();

/// `userDataDir() / sub`, created if missing; throws ConfigError if it cannot be.
std::filesystem::path userDataFolder(const std::string& sub);

/// The shipped data folder of this program (first of its own roots that exists), for messages.
std::filesystem::path programDataDir();

}  // namespace ballplate::config
