// Where the program looks for its shipped data and keeps the user's files.
#include "ballplate/config/data_paths.hpp"

#include "../test_paths.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>

namespace ballplate::config {
namespace {

namespace fs = std::filesystem;

// Sets an environment variable for one test and restores it after.
class ScopedEnv {
  public:
    ScopedEnv(const char* name, const std::string& value) : name_(name) {
        if (const char* old = getenv(name))
            old_ = old;
        setenv(name, value.c_str(), 1);
    }
    ~ScopedEnv() {
        if (old_)
            setenv(name_, old_->c_str(), 1);
        else
            unsetenv(name_);
    }

  private:
    const char* name_;
    std::optional<std::string> old_;
};

fs::path scratch(const std::string& name) {
    const fs::path dir = ballplate::testing::scratchPath("paths_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void writeFile(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
}

TEST(DataPaths, UserFoldersFollowXdgAndFallBackToHome) {
    const fs::path home = scratch("home");
    ScopedEnv homeEnv("HOME", home.string());
    {
        ScopedEnv data("XDG_DATA_HOME", "/elsewhere/data");
        ScopedEnv config("XDG_CONFIG_HOME", "/elsewhere/config");
        EXPECT_EQ(userDataDir(), fs::path("/elsewhere/data/ballplate"));
        EXPECT_EQ(userConfigDir(), fs::path("/elsewhere/config/ballplate"));
    }
    // The XDG rules: an unset or relative value means the default under $HOME.
    ScopedEnv relative("XDG_DATA_HOME", "relative/data");
    EXPECT_EQ(userDataDir(), home / ".local/share/ballplate");
    unsetenv("XDG_CONFIG_HOME");
    EXPECT_EQ(userConfigDir(), home / ".config/ballplate");
}

TEST(DataPaths, UserCopiesComeBeforeTheShippedFiles) {
    const fs::path home = scratch("override");
    ScopedEnv homeEnv("HOME", home.string());
    ScopedEnv data("XDG_DATA_HOME", (home / "data").string());
    // From the build folder, the shipped file is the source tree's.
    const std::string shipped = findDataFile("calib/rig.json");
    EXPECT_EQ(fs::path(shipped), fs::path(BALLPLATE_SOURCE_DIR) / "calib/rig.json");
    EXPECT_EQ(programDataDir(), fs::path(BALLPLATE_SOURCE_DIR));
    writeFile(home / "data/ballplate/calib/rig.json", "{}");
    EXPECT_EQ(fs::path(findDataFile("calib/rig.json")), home / "data/ballplate/calib/rig.json");
    {
        ScopedEnv forced("BALLPLATE_DATA_DIR", (home / "forced").string());
        writeFile(home / "forced/calib/rig.json", "{}");
        EXPECT_EQ(fs::path(findDataFile("calib/rig.json")), home / "forced/calib/rig.json");
    }
    // A file nowhere comes back as asked, so the caller's error names it.
    EXPECT_EQ(findDataFile("calib/no_such.json"), "calib/no_such.json");
}

TEST(DataPaths, UserDataFolderIsCreatedOrNamedInTheError) {
    const fs::path home = scratch("create");
    ScopedEnv data("XDG_DATA_HOME", (home / "data").string());
    const fs::path folder = userDataFolder("calib");
    EXPECT_EQ(folder, home / "data/ballplate/calib");
    EXPECT_TRUE(fs::is_directory(folder));
    writeFile(home / "blocked", "a file where a folder should go");
    ScopedEnv blocked("XDG_DATA_HOME", (home / "blocked").string());
    try {
        userDataFolder("calib");
        FAIL() << "expected a ConfigError";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("blocked/ballplate/calib"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace ballplate::config
