#pragma once

#include <string>
#include <string_view>

namespace ballplate::common {

/// The SHA-256 digest of `bytes` as 64 lower-case hex digits (FIPS 180-4), to name a file's
/// content in a recording.
std::string sha256Hex(std::string_view bytes);

}  // namespace ballplate::common
