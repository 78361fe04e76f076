#pragma once

#include <string>

namespace ballplate::testing {

/// A path inside the source tree, for the shipped data files.
inline std::string sourcePath(const std::string& relative) {
    return std::string(BALLPLATE_SOURCE_DIR) + "/" + relative;
}

}  // namespace ballplate::testing
