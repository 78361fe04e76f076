#pragma once

#include <string>

namespace ballplate::common {

/// This build's version ("0.9.0"), from the project's CMakeLists.
std::string appVersion();

}  // namespace ballplate::common
