#pragma once

#include <filesystem>
#include <string>

namespace ballplate::config {

/// Where the session logs go: userStateDir()/logs.
std::filesystem::path sessionLogFolder();

/// Starts this run's session log in sessionLogFolder(), keeping the last 20 sessions, and
/// records what started it (`what`: "window", "link", …). A folder that cannot be written is
/// said on stderr and the run goes on without a file. Returns the file, or empty.
std::filesystem::path openSessionLog(const std::string& what);

}  // namespace ballplate::config
