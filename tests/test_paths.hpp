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

}  // namespace ballplate::testing
