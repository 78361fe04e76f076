#include <gtest/gtest.h>

#include <cmath>

#include "ballplate/pipeline/target_runner.hpp"

namespace ballplate::pipeline {
namespace {

TargetSettings circle(double periodS) {
    TargetSettings t;
    t.trajectory =
        control::TrajectorySpec{control::TrajectoryKind::Circle, 0.0, 0.0, 0.08, periodS};
    return t;
}

// Feeds `laps` laps of a ball that runs 2 mm outside the circle, seen at 30 fps.
void runOutside(TargetRunner& runner, double fromS, double laps, double periodS) {
    for (double t = fromS; t < fromS + laps * periodS; t += 1.0 / 30.0) {
        const control::Setpoint p = runner.at(t);
        const double r = std::hypot(p.xM, p.yM);
        runner.observe(t, {true, p.xM * (r + 0.002) / r, p.yM * (r + 0.002) / r, t, {}});
    }
}

// A learnt path moves what the loops aim at, not the setpoint shown and judged; a new path or
// learning switched off forgets it.
TEST(TargetRunner, LearntLapsMoveTheAimAndANewPathForgetsThem) {
    TargetRunner runner(0.14);
    runner.take(circle(4.0), 10.0);
    runner.learnLaps(true);
    LoopSnapshot s;
    runner.describe(10.0, &s);
    EXPECT_EQ(s.lapsLearnt, 0);
    runOutside(runner, 10.0, 4.0, 4.0);
    runner.describe(26.0, &s);
    EXPECT_EQ(s.lapsLearnt, 2);
    // The aim is moved inward by 0.3 of what the ball ran out, per lap learnt (this ball runs
    // out whatever the aim, so nothing is given back).
    const control::Setpoint path = runner.at(27.0), aim = runner.aimAt(27.0);
    EXPECT_NEAR(std::hypot(path.xM, path.yM), 0.08, 1e-12);
    EXPECT_NEAR(std::hypot(aim.xM, aim.yM), 0.08 - 2 * 0.3 * 0.002, 1e-4);
    runner.take(circle(5.0), 27.0);
    EXPECT_EQ(runner.aimAt(28.0), runner.at(28.0));
    runOutside(runner, 27.0, 3.0, 5.0);
    EXPECT_NE(runner.aimAt(43.0), runner.at(43.0));
    runner.learnLaps(false);
    EXPECT_EQ(runner.aimAt(43.0), runner.at(43.0));
    runner.describe(43.0, &s);
    EXPECT_EQ(s.lapsLearnt, -1);
}

// A drawn path is learnt as a generated one is: its lap is its length at its speed (a rounded
// 8 cm square at 8 cm/s, just under 4 s), and the aim moves by 0.3 of what the ball ran off it
// per lap learnt. A path drawn too small to have a lap of a second is not learnt.
TEST(TargetRunner, ADrawnPathIsLearntLapByLapAndATinyOneIsNot) {
    TargetSettings square;
    square.drawnPath = {{-0.04, -0.04}, {0.04, -0.04}, {0.04, 0.04}, {-0.04, 0.04}};
    square.drawnPathSpeedMps = 0.08;
    const double lapS = control::drawnPathLoop(square.drawnPath, 0.08).lapS(0.08);
    ASSERT_GT(lapS, 3.0);
    ASSERT_LT(lapS, 4.0);
    TargetRunner runner(0.14);
    runner.learnLaps(true);
    runner.take(square, 0.0);
    ASSERT_TRUE(runner.learning());
    // The ball runs 2 mm to the +x side of the path all the way round.
    for (double t = 0.0; t < 4.0 * lapS; t += 1.0 / 30.0) {
        const control::Setpoint p = runner.at(t);
        runner.observe(t, {true, p.xM + 0.002, p.yM, t, {}});
    }
    LoopSnapshot s;
    runner.describe(4.0 * lapS, &s);
    EXPECT_EQ(s.lapsLearnt, 2);  // the first lap is only watched; laps 2 and 3 are learnt
    const double t = 4.0 * lapS + 0.3 * lapS;
    const control::Setpoint path = runner.at(t), aim = runner.aimAt(t);
    EXPECT_NEAR(aim.xM - path.xM, -2 * 0.3 * 0.002, 1e-4);
    EXPECT_NEAR(aim.yM - path.yM, 0.0, 1e-4);
    // The next lap of the path is the same as this one: the lap is the loop's.
    EXPECT_NEAR(runner.at(t + lapS).xM, path.xM, 1e-9);
    EXPECT_NEAR(runner.at(t + lapS).yM, path.yM, 1e-9);

    TargetSettings dot;
    dot.drawnPath = {{0.01, 0.0}, {0.012, 0.0}};
    dot.drawnPathSpeedMps = 0.05;
    runner.take(dot, 20.0);
    EXPECT_FALSE(runner.learning());
    EXPECT_EQ(runner.aimAt(21.0), runner.at(21.0));
}

}  // namespace
}  // namespace ballplate::pipeline
