#include "ballplate/config/data_paths.hpp"

#include <algorithm>
#include <cstdlib>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::config {
namespace fs = std::filesystem;
namespace {

// An XDG base folder: the variable if it holds an absolute path, else ~/`fallback`.
fs::path xdgBase(const char* variable, const char* fallback) {
    if (const char* value = std::getenv(variable); value && value[0] == '/')
        return value;
    const char* home = std::getenv("HOME");
    return fs::path(home && home[0] ? home : "/tmp") / fallback;
}

bool isInside(const fs::path& path, const fs::path& folder) {
    const auto [end, _] = std::mismatch(folder.begin(), folder.end(), path.begin(), path.end());
    return end == folder.end();
}

// The program's own data: the trees it was built from when it runs from its build folder
// (developers, tests), else the installed layout beside the executable.
std::vector<fs::path> programRoots() {
    std::error_code error;
    const fs::path exe = fs::canonical("/proc/self/exe", error);
    const fs::path build = fs::weakly_canonical(BALLPLATE_BUILD_DIR, error);
    if (!exe.empty() && isInside(exe, build))
        return {BALLPLATE_SOURCE_DIR, build};
    return {exe.parent_path().parent_path() / "share" / "ballplate"};
}

}  // namespace

std::vector<fs::path> dataRoots() {
    std::vector<fs::path> roots;
    if (const char* dir = std::getenv("BALLPLATE_DATA_DIR"); dir && dir[0])
        roots.emplace_back(dir);
    roots.push_back(userDataDir());
    for (fs::path& root : programRoots())
        roots.push_back(std::move(root));
    return roots;
}

std::string findDataFile(const std::string& relative) {
    for (const auto& root : dataRoots()) {
        const fs::path candidate = root / relative;
        std::error_code error;
        if (fs::is_regular_file(candidate, error))
            return candidate.string();
    }
    return relative;
}

std::string findManual() {
    std::error_code error;
    const fs::path exe = fs::canonical("/proc/self/exe", error);
    const fs::path build = fs::weakly_canonical(BALLPLATE_BUILD_DIR, error);
    const fs::path manual =
        !exe.empty() && isInside(exe, build)
            ? fs::path(BALLPLATE_SOURCE_DIR) / "README.md"
            : exe.parent_path().parent_path() / "share" / "doc" / "ballplate" / "README.md";
    return fs::is_regular_file(manual, error) ? manual.string() : std::string();
}

fs::path userConfigDir() {
    return xdgBase("XDG_CONFIG_HOME", ".config") / "ballplate";
}

fs::path userDataDir() {
    return xdgBase("XDG_DATA_HOME", ".local/share") / "ballplate";
}

fs::path userStateDir() {
    return xdgBase("XDG_STATE_HOME", ".local/state") / "ballplate";
}

fs::path userDataFolder(const std::string& sub) {
    const fs::path folder = userDataDir() / sub;
    std::error_code error;
    fs::create_directories(folder, error);
    if (error)
        throw ConfigError(folder.string() + ": cannot create the folder: " + error.message());
    return folder;
}

fs::path programDataDir() {
    return programRoots().front();
}

}  // namespace ballplate::config
