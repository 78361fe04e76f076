#pragma once
// How the bench commands print a figure that may not apply.
#include <cstdio>
#include <optional>
#include <string>

namespace ballplate::bench {

/// `value` printed with `format`, or "-" when there is none.
inline std::string figure(const std::optional<double>& value, const char* format) {
    if (!value)
        return "-";
    char text[32];
    std::snprintf(text, sizeof text, format, *value);
    return text;
}

}  // namespace ballplate::bench
