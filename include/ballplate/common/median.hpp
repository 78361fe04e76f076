#pragma once

#include <algorithm>
#include <vector>

namespace ballplate {

/// The middle of `values` (of an even count, the upper of the two middles); T{} when empty.
template <typename T>
T median(std::vector<T> values) {
    if (values.empty())
        return T{};
    const auto middle = values.begin() + values.size() / 2;
    std::nth_element(values.begin(), middle, values.end());
    return *middle;
}

}  // namespace ballplate
