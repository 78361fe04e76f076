#include "ballplate/config/session_log.hpp"

#include <unistd.h>

#include <cstdio>
#include <stdexcept>

#include "ballplate/common/event_log.hpp"
#include "ballplate/config/data_paths.hpp"

namespace ballplate::config {

std::filesystem::path sessionLogFolder() {
    return userStateDir() / "logs";
}

std::filesystem::path openSessionLog(const std::string& what) {
    constexpr int kSessionsKept = 20;
    try {
        const auto file =
            common::EventLog::global().openSessionFile(sessionLogFolder(), kSessionsKept);
        common::logEvent(common::LogLevel::Info, "session",
                         "ballplate " BALLPLATE_VERSION_TEXT " started (" + what + "), pid " +
                             std::to_string(::getpid()));
        return file;
    } catch (const std::runtime_error& e) {
        std::fprintf(stderr, "ballplate: no session log: %s\n", e.what());
        return {};
    }
}

}  // namespace ballplate::config
