#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ballplate::common {

/// How much an event matters; Off logs nothing.
enum class LogLevel { Debug, Info, Warning, Error, Off };

/// The level named `name` ("debug", "info", "warning", "error", "off"), if it is one.
std::optional<LogLevel> parseLogLevel(std::string_view name);
/// The name of `level`, as parseLogLevel takes it.
std::string_view logLevelName(LogLevel level);

/// One thing that happened: when, how much it matters, which part said it, and what.
struct LogEvent {
    std::chrono::system_clock::time_point at;
    LogLevel level = LogLevel::Info;
    std::string category;  ///< "safety", "link", "commission", "window", …
    std::string message;
};

/// One line for people and files: "2026-12-18 02:17:03.123 warning safety: …" (local time).
std::string formatLogEvent(const LogEvent& event);

/// The process's event log: a small levelled, categorised logger. Events at the level or above
/// go to the session file (if one is open), to stderr (if asked), and to every listener. Safe
/// from any thread; a listener is called on the logging thread with the log's lock held, so it
/// must be quick and must not log.
class EventLog {
  public:
    /// The one the whole program shares.
    static EventLog& global();

    EventLog() = default;
    ~EventLog();
    EventLog(const EventLog&) = delete;
    EventLog& operator=(const EventLog&) = delete;

    /// Records `message` from `category` at `level`.
    void log(LogLevel level, std::string category, std::string message);
    /// The lowest level recorded (Info unless set).
    void setLevel(LogLevel level);
    LogLevel level() const;

    /// Starts a new session file in `folder` (created if missing), named by the time and the
    /// process, and removes the oldest session files there beyond `keep`. Returns its path;
    /// throws std::runtime_error naming the folder if it cannot be written.
    std::filesystem::path openSessionFile(const std::filesystem::path& folder, int keep = 20);
    /// The session file being written, empty if none.
    std::filesystem::path sessionFile() const;
    /// Stops writing the session file.
    void closeSessionFile();
    /// Echoes every recorded event to stderr too (the command line's --log-level).
    void echoToStderr(bool echo);

    /// Calls `listener` for every recorded event from now on; returns its id.
    int addListener(std::function<void(const LogEvent&)> listener);
    /// Stops calling the listener `id`.
    void removeListener(int id);
    /// The last events recorded (at most 1000), oldest first, for a view opened late.
    std::vector<LogEvent> recent() const;

  private:
    mutable std::mutex mutex_;
    LogLevel level_ = LogLevel::Info;
    std::FILE* file_ = nullptr;
    std::filesystem::path filePath_;
    bool echo_ = false;
    int nextListener_ = 1;
    std::map<int, std::function<void(const LogEvent&)>> listeners_;
    std::vector<LogEvent> recent_;
};

/// EventLog::global().log(level, category, message).
void logEvent(LogLevel level, std::string category, std::string message);

}  // namespace ballplate::common
