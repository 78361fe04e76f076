#include "ballplate/common/reason_tally.hpp"

#include <gtest/gtest.h>

namespace ballplate {
namespace {

TEST(ReasonTally, ReasonsThatDifferOnlyInTheirFiguresAreOneWithTheRangeTheyTook) {
    ReasonTally tally;
    tally.add("the corners leave the tilt in doubt by 1.2° (a pose may leave 0.7°)");
    tally.add("no markers");
    tally.add("the corners leave the tilt in doubt by 0.8° (a pose may leave 0.7°)");
    tally.add("the corners leave the tilt in doubt by 10.4° (a pose may leave 0.7°)");
    tally.add("no markers");
    EXPECT_EQ(tally.total(), 5);
    EXPECT_EQ(tally.summary(),
              "no markers 2; the corners leave the tilt in doubt by 0.8–10.4° (a pose may leave "
              "0.7°) 3");
}

TEST(ReasonTally, OtherWordsAreOtherReasonsAndFiguresKeepHowTheyWereWritten) {
    ReasonTally tally;
    tally.add("the markers span 12 % of the board");
    tally.add("the corners span 9 % of the board");
    tally.add("the corners span 17 % of the board");
    tally.add("fits at 0.50 px");
    tally.add("fits at 0.5 px");  // the same value: the first wording is kept
    EXPECT_EQ(tally.summary(),
              "fits at 0.50 px 2; the corners span 9–17 % of the board 2; the markers span 12 % "
              "of the board 1");
}

TEST(ReasonTally, NothingCountedSaysNothing) {
    const ReasonTally tally;
    EXPECT_EQ(tally.total(), 0);
    EXPECT_EQ(tally.summary(), "");
}

}  // namespace
}  // namespace ballplate
