#include "ballplate/config/data_paths.hpp"

#include <cstdlib>
#include <filesystem>
#include <vector>

namespace ballplate::config {

std::string findDataFile(const std::string& relative, const std::string& executablePath) {
    namespace fs = std::filesystem;
    std::vector<fs::path> roots;
    if (const char* dir = std::getenv("BALLPLATE_DATA_DIR"))
        roots.emplace_back(dir);
    roots.emplace_back(fs::current_path());
    if (!executablePath.empty()) {
        std::error_code error;
        const fs::path exe = fs::canonical(executablePath, error);
        if (!error)
            roots.push_back(exe.parent_path().parent_path());
    }
    roots.emplace_back(BALLPLATE_SOURCE_DIR);
    for (const auto& root : roots) {
        const fs::path candidate = root / relative;
        std::error_code error;
        if (fs::is_regular_file(candidate, error))
            return candidate.string();
    }
    return relative;
}

}  // namespace ballplate::config
