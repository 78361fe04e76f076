#include "ballplate/common/median.hpp"

#include <gtest/gtest.h>

namespace ballplate {
namespace {

TEST(Median, IsTheMiddleValueOrTheUpperOfTwo) {
    EXPECT_DOUBLE_EQ(median(std::vector<double>{3.0, 1.0, 2.0}), 2.0);
    EXPECT_DOUBLE_EQ(median(std::vector<double>{4.0, 1.0, 3.0, 2.0}), 3.0);
    EXPECT_EQ(median(std::vector<int>{7}), 7);
    EXPECT_EQ(median(std::vector<int>{}), 0);
}

TEST(Median, LeavesItsArgumentAlone) {
    const std::vector<int> values{5, 1, 4};
    EXPECT_EQ(median(values), 4);
    EXPECT_EQ(values, (std::vector<int>{5, 1, 4}));
}

}  // namespace
}  // namespace ballplate
