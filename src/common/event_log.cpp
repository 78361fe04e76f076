#include "ballplate/common/event_log.hpp"

#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <stdexcept>
#include <system_error>

namespace ballplate::common {
namespace {

constexpr std::size_t kRecentEvents = 1000;
constexpr const char* kSessionPrefix = "session-";
constexpr const char* kSessionSuffix = ".log";

std::string localTime(std::chrono::system_clock::time_point at, const char* format) {
    const std::time_t seconds = std::chrono::system_clock::to_time_t(at);
    std::tm parts{};
    localtime_r(&seconds, &parts);
    char text[64];
    std::strftime(text, sizeof text, format, &parts);
    return text;
}

bool isSessionFile(const std::filesystem::path& path) {
    const std::string name = path.filename().string();
    return name.rfind(kSessionPrefix, 0) == 0 && name.size() > 12 &&
           name.compare(name.size() - 4, 4, kSessionSuffix) == 0;
}

// Keeps the newest `keep` session files in `folder` (their names sort by time).
void removeOldSessions(const std::filesystem::path& folder, int keep) {
    std::vector<std::filesystem::path> sessions;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
        if (entry.is_regular_file(error) && isSessionFile(entry.path()))
            sessions.push_back(entry.path());
    }
    std::sort(sessions.begin(), sessions.end());
    const std::size_t kept = static_cast<std::size_t>(std::max(keep, 1));
    for (std::size_t i = 0; i + kept < sessions.size(); ++i)
        std::filesystem::remove(sessions[i], error);
}

}  // namespace

std::optional<LogLevel> parseLogLevel(std::string_view name) {
    for (LogLevel level :
         {LogLevel::Debug, LogLevel::Info, LogLevel::Warning, LogLevel::Error, LogLevel::Off}) {
        if (logLevelName(level) == name)
            return level;
    }
    return std::nullopt;
}

std::string_view logLevelName(LogLevel level) {
    switch (level) {
        case LogLevel::Debug:
            return "debug";
        case LogLevel::Info:
            return "info";
        case LogLevel::Warning:
            return "warning";
        case LogLevel::Error:
            return "error";
        case LogLevel::Off:
            break;
    }
    return "off";
}

std::string formatLogEvent(const LogEvent& event) {
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(event.at.time_since_epoch()) % 1000;
    char millis[8];
    std::snprintf(millis, sizeof millis, ".%03d", static_cast<int>(ms.count()));
    return localTime(event.at, "%Y-%m-%d %H:%M:%S") + millis + " " +
           std::string(logLevelName(event.level)) + " " + event.category + ": " + event.message;
}

EventLog& EventLog::global() {
    static EventLog log;
    return log;
}

EventLog::~EventLog() {
    closeSessionFile();
}

void EventLog::log(LogLevel level, std::string category, std::string message) {
    if (level == LogLevel::Off)
        return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (level < level_)
        return;
    LogEvent event{std::chrono::system_clock::now(), level, std::move(category),
                   std::move(message)};
    const std::string line = formatLogEvent(event);
    if (file_) {
        std::fprintf(file_, "%s\n", line.c_str());
        std::fflush(file_);  // a crash or a pulled plug loses nothing already logged
    }
    if (echo_)
        std::fprintf(stderr, "%s\n", line.c_str());
    for (const auto& [id, listener] : listeners_)
        listener(event);
    recent_.push_back(std::move(event));
    if (recent_.size() > kRecentEvents)
        recent_.erase(recent_.begin(), recent_.begin() + (recent_.size() - kRecentEvents));
}

void EventLog::setLevel(LogLevel level) {
    std::lock_guard<std::mutex> lock(mutex_);
    level_ = level;
}

LogLevel EventLog::level() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return level_;
}

std::filesystem::path EventLog::openSessionFile(const std::filesystem::path& folder, int keep) {
    std::error_code error;
    std::filesystem::create_directories(folder, error);
    if (error)
        throw std::runtime_error(folder.string() +
                                 ": cannot create the log folder: " + error.message());
    const auto now = std::chrono::system_clock::now();
    const std::filesystem::path path = folder / (kSessionPrefix + localTime(now, "%Y%m%d-%H%M%S") +
                                                 "-" + std::to_string(::getpid()) + kSessionSuffix);
    std::FILE* file = std::fopen(path.c_str(), "a");
    if (!file)
        throw std::runtime_error(path.string() + ": cannot write the session log");
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (file_)
            std::fclose(file_);
        file_ = file;
        filePath_ = path;
    }
    removeOldSessions(folder, keep);
    return path;
}

std::filesystem::path EventLog::sessionFile() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return filePath_;
}

void EventLog::closeSessionFile() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (file_)
        std::fclose(file_);
    file_ = nullptr;
    filePath_.clear();
}

void EventLog::echoToStderr(bool echo) {
    std::lock_guard<std::mutex> lock(mutex_);
    echo_ = echo;
}

int EventLog::addListener(std::function<void(const LogEvent&)> listener) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int id = nextListener_++;
    listeners_.emplace(id, std::move(listener));
    return id;
}

void EventLog::removeListener(int id) {
    std::lock_guard<std::mutex> lock(mutex_);
    listeners_.erase(id);
}

std::vector<LogEvent> EventLog::recent() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return recent_;
}

void logEvent(LogLevel level, std::string category, std::string message) {
    EventLog::global().log(level, std::move(category), std::move(message));
}

}  // namespace ballplate::common
