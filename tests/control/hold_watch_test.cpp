#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ballplate/control/hold_watch.hpp"

namespace ballplate::control {
namespace {

TEST(HoldWatch, HoldsOnlyAfterTheBallStaysInTheBandForTheTime) {
    HoldWatch watch(0.0015, 2.0);
    double t = 0.0;
    for (; t < 1.99; t += 0.01)
        EXPECT_FALSE(watch.note(true, 0.001, t)) << t;
    EXPECT_TRUE(watch.note(true, 0.001, 2.0));
    EXPECT_TRUE(watch.held());
}

TEST(HoldWatch, LeavingTheBandOrASetpointOnTheMoveEndsTheHoldAtOnce) {
    HoldWatch watch(0.0015, 2.0);
    watch.note(true, 0.0, 0.0);
    ASSERT_TRUE(watch.note(true, 0.0, 2.5));
    EXPECT_FALSE(watch.note(true, 0.0016, 2.6));
    // The count starts again from the next step inside the band.
    EXPECT_FALSE(watch.note(true, 0.0, 2.7));
    EXPECT_FALSE(watch.note(true, 0.0, 4.6));
    EXPECT_TRUE(watch.note(true, 0.0, 4.7));
    EXPECT_FALSE(watch.note(false, 0.0, 4.8));
    EXPECT_FALSE(watch.held());
    EXPECT_FALSE(watch.note(true, std::nan(""), 7.0));
    watch.note(true, 0.0, 7.1);
    watch.reset();
    EXPECT_FALSE(watch.held());
    EXPECT_FALSE(watch.note(true, 0.0, 9.0));
}

TEST(HoldWatch, RefusesABandOrTimeThatMeansNothing) {
    EXPECT_THROW(HoldWatch(0.0, 1.0), std::invalid_argument);
    EXPECT_THROW(HoldWatch(0.001, -1.0), std::invalid_argument);
    EXPECT_THROW(HoldWatch(std::nan(""), 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace ballplate::control
