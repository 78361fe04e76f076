#pragma once

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace ballplate::testing {

/// A path inside the source tree, for the shipped data files.
inline std::string sourcePath(const std::string& relative) {
    return std::string(BALLPLATE_SOURCE_DIR) + "/" + relative;
}

/// A new, empty folder of this test's own under the temporary folder (named `prefix` and a
/// unique tail), so tests running side by side never share one.
inline std::filesystem::path scratchFolder(const std::string& prefix) {
    std::string pattern = (std::filesystem::temp_directory_path() / prefix).string();
    pattern.append("_XXXXXX");
    if (!mkdtemp(pattern.data()))
        throw std::runtime_error("cannot make a folder like " + pattern);
    return pattern;
}

/// A folder of this test process's own, made on first use and removed with its contents when
/// the process ends: ctest runs each test in a process, so no two tests share a file name.
inline const std::filesystem::path& processScratchFolder() {
    static const struct Folder {
        std::filesystem::path path = scratchFolder("ballplate_test");
        ~Folder() {
            std::error_code ignored;  // a test that left a file open must not fail at exit
            std::filesystem::remove_all(path, ignored);
        }
    } folder;
    return folder.path;
}

/// `name` inside this process's scratch folder.
inline std::string scratchPath(const std::string& name) {
    return (processScratchFolder() / name).string();
}

}  // namespace ballplate::testing
