#pragma once

#include <cstdlib>

namespace ballplate::testing {

/// How much longer than usual a wall-clock ceiling may be: tests wait on events and on twin or
/// simulated time, and a ceiling only ends a wait that will never succeed. Under sanitizers
/// (tools/sanitize.sh) code runs 5–10 times slower, and BALLPLATE_TIME_SCALE stretches them.
inline double timeScale() {
    const char* text = std::getenv("BALLPLATE_TIME_SCALE");
    const double scale = text ? std::atof(text) : 1.0;
    return scale >= 1.0 ? scale : 1.0;
}

}  // namespace ballplate::testing
