#include <gtest/gtest.h>

#include "ballplate/control/sequence.hpp"

namespace ballplate::control {
namespace {

SequenceTarget point(double x, double y, double dwellS = 1.0, double timeoutS = 5.0) {
    SequenceTarget t;
    t.point = {x, y};
    t.toleranceM = 0.01;
    t.dwellS = dwellS;
    t.timeoutS = timeoutS;
    return t;
}

BallMeasurement at(double x, double y, double t) {
    return {true, x, y, t, {}};
}

// The next target starts only once the ball has stayed inside for the whole dwell; leaving
// restarts the dwell, and an unseen ball is never inside.
TEST(Sequence, ATargetIsDoneAfterAnUnbrokenDwell) {
    SequenceRunner runner({point(0.05, 0.0), point(-0.05, 0.0)}, 0.0);
    EXPECT_DOUBLE_EQ(runner.setpointAt(0.0).xM, 0.05);
    runner.observe(0.5, at(0.0, 0.0, 0.5));    // far
    runner.observe(1.0, at(0.045, 0.0, 1.0));  // inside from 1.0
    runner.observe(1.6, at(0.05, 0.0, 1.6));
    runner.observe(1.7, {false, 0.05, 0.0, 1.7, {}});  // lost: not inside
    runner.observe(1.8, at(0.05, 0.0, 1.8));           // inside again from 1.8
    runner.observe(2.7, at(0.05, 0.0, 2.7));
    EXPECT_EQ(runner.currentIndex(), 0u);
    runner.observe(2.8, at(0.05, 0.0, 2.8));  // 1.0 s since 1.8
    EXPECT_EQ(runner.currentIndex(), 1u);
    EXPECT_DOUBLE_EQ(runner.setpointAt(2.9).xM, -0.05);
    const TargetRecord& first = runner.records().front();
    EXPECT_DOUBLE_EQ(*first.enteredS, 1.8);
    EXPECT_DOUBLE_EQ(*first.doneS, 2.8);
    EXPECT_DOUBLE_EQ(runner.records()[1].startS, 2.8);
}

TEST(Sequence, ATargetNotReachedInTimeIsAFailureAndTheNextStarts) {
    SequenceRunner runner({point(0.05, 0.0, 1.0, 2.0), point(-0.05, 0.0)}, 1.0);
    runner.observe(2.9, at(0.0, 0.0, 2.9));
    EXPECT_EQ(runner.currentIndex(), 0u);
    runner.observe(3.0, at(0.0, 0.0, 3.0));
    EXPECT_EQ(runner.currentIndex(), 1u);
    EXPECT_TRUE(runner.records()[0].timedOut);
    EXPECT_FALSE(runner.succeeded());
}

TEST(Sequence, APathIsDoneAfterItsLapsAndItsEndIsHeld) {
    SequenceTarget circle;
    circle.path = TrajectorySpec{TrajectoryKind::Circle, 0.0, 0.0, 0.05, 2.0};
    circle.laps = 2;
    SequenceRunner runner({circle}, 1.0);
    EXPECT_NEAR(runner.setpointAt(1.5).yM, 0.05, 1e-12);  // a quarter lap in
    runner.observe(4.9, at(0, 0, 4.9));
    EXPECT_FALSE(runner.finished());
    runner.observe(5.0, at(0, 0, 5.0));
    EXPECT_TRUE(runner.finished());
    EXPECT_TRUE(runner.succeeded());
    const Setpoint held = runner.setpointAt(9.0);
    EXPECT_NEAR(held.xM, 0.05, 1e-9);
    EXPECT_EQ(held.vxMps, 0.0);
}

TEST(Sequence, BadTargetsAreRefusedNamingWhich) {
    SequenceTarget bad = point(0.0, 0.0);
    bad.toleranceM = 0.0;
    try {
        SequenceRunner({point(0, 0), bad}, 0.0);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("target 2"), std::string::npos) << e.what();
    }
    SequenceTarget laps;
    laps.path = TrajectorySpec{TrajectoryKind::Circle, 0.0, 0.0, 0.05, 2.0};
    laps.laps = 0;
    EXPECT_NE(laps.validate(), "");
}

}  // namespace
}  // namespace ballplate::control
