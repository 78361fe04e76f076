// The event log on its own: levels, the session file and its rotation, listeners.
#include "ballplate/common/event_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace ballplate::common {
namespace {

namespace fs = std::filesystem;

fs::path freshFolder() {
    std::string pattern = (fs::temp_directory_path() / "ballplate_log_XXXXXX").string();
    EXPECT_NE(mkdtemp(pattern.data()), nullptr);
    return pattern;
}

std::string contents(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(EventLog, LevelsAreNamedAndParsedBothWays) {
    for (LogLevel level :
         {LogLevel::Debug, LogLevel::Info, LogLevel::Warning, LogLevel::Error, LogLevel::Off})
        EXPECT_EQ(parseLogLevel(logLevelName(level)), level);
    EXPECT_FALSE(parseLogLevel("verbose").has_value());
    EXPECT_FALSE(parseLogLevel("INFO").has_value());
}

// Every event at the level or above goes to the file as one line with its level and category;
// those below it go nowhere.
TEST(EventLog, TheSessionFileHoldsWhatIsAtTheLevelOrAbove) {
    const fs::path folder = freshFolder();
    EventLog log;
    log.setLevel(LogLevel::Info);
    const fs::path file = log.openSessionFile(folder);
    EXPECT_EQ(file.parent_path(), folder);
    EXPECT_EQ(log.sessionFile(), file);
    log.log(LogLevel::Debug, "safety", "not recorded");
    log.log(LogLevel::Warning, "safety", "control loop: armed -> stopped (E-stop)");
    log.log(LogLevel::Error, "link", "the link to the firmware was lost");
    const std::string text = contents(file);  // flushed per event: readable at once
    EXPECT_EQ(text.find("not recorded"), std::string::npos) << text;
    EXPECT_NE(text.find(" warning safety: control loop: armed -> stopped (E-stop)\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find(" error link: the link to the firmware was lost\n"), std::string::npos)
        << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2);
    EXPECT_EQ(log.recent().size(), 2u);
    log.closeSessionFile();
    fs::remove_all(folder);
}

// A new session removes the oldest beyond the number kept, and leaves other files alone.
TEST(EventLog, OnlyTheLastSessionsAreKept) {
    const fs::path folder = freshFolder();
    for (int i = 0; i < 25; ++i) {
        char name[64];
        std::snprintf(name, sizeof name, "session-20260101-0000%02d-1.log", i);
        std::ofstream(folder / name) << "old\n";
    }
    std::ofstream(folder / "notes.txt") << "mine\n";
    EventLog log;
    const fs::path file = log.openSessionFile(folder, 20);
    std::vector<std::string> sessions;
    for (const auto& entry : fs::directory_iterator(folder))
        if (entry.path().extension() == ".log")
            sessions.push_back(entry.path().filename().string());
    std::sort(sessions.begin(), sessions.end());
    ASSERT_EQ(sessions.size(), 20u);
    EXPECT_EQ(sessions.front(), "session-20260101-000006-1.log") << "the oldest six went";
    EXPECT_EQ(sessions.back(), file.filename().string()) << "the new one is the newest";
    EXPECT_TRUE(fs::exists(folder / "notes.txt"));
    log.closeSessionFile();
    fs::remove_all(folder);
}

TEST(EventLog, AFolderThatCannotBeMadeIsNamed) {
    EventLog log;
    try {
        log.openSessionFile("/proc/no_such_folder/logs");
        FAIL() << "a session file was opened";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/proc/no_such_folder/logs"), std::string::npos);
    }
    EXPECT_TRUE(log.sessionFile().empty());
}

// Listeners hear every recorded event from any thread, and nothing after they leave.
TEST(EventLog, ListenersHearEventsFromAnyThread) {
    EventLog log;
    std::vector<std::string> heard;
    const int id = log.addListener([&](const LogEvent& e) { heard.push_back(e.message); });
    std::thread([&] { log.log(LogLevel::Info, "flash", "flashed"); }).join();
    log.log(LogLevel::Debug, "flash", "below the level");
    log.removeListener(id);
    log.log(LogLevel::Error, "flash", "after leaving");
    EXPECT_EQ(heard, std::vector<std::string>{"flashed"});
}

}  // namespace
}  // namespace ballplate::common
