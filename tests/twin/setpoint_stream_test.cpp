// Setpoints that arrive one after another (a program, a joystick, clicks in quick succession),
// run through the whole closed loop on the twin: a stream is followed as its path is, a step
// given once moves as it always did, and a stream that stops does not carry the ball past its
// end.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../test_paths.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/trajectory.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"
#include "ballplate/twin/twin_population.hpp"

namespace ballplate::twin {
namespace {

const config::RigConfig& rig() {
    static const config::RigConfig r =
        config::loadRigConfig(ballplate::testing::sourcePath("calib/rig.json"));
    return r;
}

// The issue's circle: 6 cm radius, a lap in 3 s, three laps.
control::TrajectorySpec issueCircle() {
    control::TrajectorySpec spec;
    spec.kind = control::TrajectoryKind::Circle;
    spec.radiusM = 0.06;
    spec.periodS = 3.0;
    return spec;
}

Scenario startingOn(const control::TrajectorySpec& spec, std::uint64_t seed) {
    Scenario s = builtinScenario("hold");
    s.name = "stream";
    s.seed = seed;
    s.durationS = 3.0 * spec.periodS;
    const control::Setpoint start = control::trajectorySetpoint(spec, 0.0);
    s.initialBall = {start.xM, start.yM, 0.0, 0.0};
    s.setpoints = {{0.0, start.xM, start.yM}};
    s.pushes.clear();
    return s;
}

// The circle as a path, or as fixed setpoints every `everyS`, each the path's point then.
Scenario circleAs(double everyS, std::uint64_t seed) {
    const control::TrajectorySpec spec = issueCircle();
    Scenario s = startingOn(spec, seed);
    if (everyS <= 0.0) {
        s.trajectory = ScheduledTrajectory{spec, 0.0, std::nullopt};
        return s;
    }
    s.setpoints = setpointsAlong(spec, everyS, s.durationS);
    return s;
}

// The ball against the circle at the same instant, after the first lap.
double rmsFromTheCircleMm(const SimRun& run) {
    return 1000.0 * rmsFromPathM(run, issueCircle(), issueCircle().periodS);
}

// The issue's test: a 6 cm circle in 3 s fed as setpoints every 20, 50 and 100 ms is followed
// within 1.5 × the RMS error of the same circle given as a path, on three seeds. (Moves planned
// to each point from rest left the setpoint crawling near the start, centimetres off.)
TEST(SetpointStream, ACircleFedAsPointsIsFollowedNearlyAsWellAsThePath) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const SimRun path =
            runClosedLoop(rig(), circleAs(0.0, seed), control::defaultControllerGains());
        ASSERT_FALSE(path.fellAtS);
        const double pathMm = rmsFromTheCircleMm(path);
        for (double everyS : {0.020, 0.050, 0.100}) {
            const SimRun stream =
                runClosedLoop(rig(), circleAs(everyS, seed), control::defaultControllerGains());
            ASSERT_FALSE(stream.fellAtS) << everyS;
            const double streamMm = rmsFromTheCircleMm(stream);
            std::printf(
                "seed %llu: circle as a path %.2f mm RMS, as points every %.0f ms %.2f mm\n",
                static_cast<unsigned long long>(seed), pathMm, everyS * 1000, streamMm);
            EXPECT_LE(streamMm, 1.5 * pathMm) << "points every " << everyS << " s, seed " << seed;
        }
    }
}

// The same across rigs drawn from the tuning population (latency, frame rate, servo speed,
// play, dead band, trims, one servo's scale): wherever the path is followed without dropping
// the ball, the points every 20, 50 and 100 ms drop nothing either, and on at least 9 in 10 of
// the rig-and-rate draws they are followed within 1.5 × the path's error there.
TEST(SetpointStream, ACircleFedAsPointsIsFollowedOnDrawnRigs) {
    int runs = 0, within = 0;
    for (const TwinParams& drawn : drawTwins(12, 29)) {
        Scenario path = circleAs(0.0, 1);
        path.twin = drawn;
        const SimRun asPath = runClosedLoop(rig(), path, control::defaultControllerGains());
        if (asPath.fellAtS)
            continue;  // the defaults do not hold this rig's circle: nothing to compare with
        const double pathMm = rmsFromTheCircleMm(asPath);
        for (double everyS : {0.020, 0.050, 0.100}) {
            Scenario stream = circleAs(everyS, 1);
            stream.twin = drawn;
            const SimRun asPoints = runClosedLoop(rig(), stream, control::defaultControllerGains());
            EXPECT_FALSE(asPoints.fellAtS) << describeDrawnTwin(drawn) << ", every " << everyS;
            const double streamMm = rmsFromTheCircleMm(asPoints);
            ++runs;
            within += !asPoints.fellAtS && streamMm <= 1.5 * pathMm;
            std::printf("%s: path %.2f mm, points every %.0f ms %.2f mm\n",
                        describeDrawnTwin(drawn).c_str(), pathMm, everyS * 1000, streamMm);
        }
    }
    std::printf("drawn rigs: %d of %d runs within 1.5 x the path's error\n", within, runs);
    ASSERT_GE(runs, 24);
    EXPECT_GE(within, 0.9 * runs);
}

// A step given once is one planned move, as before streams were followed: the 10 cm step
// settles within 0.75 s and overshoots at most 3 % (0.67 s and 1.2 % measured), on three seeds.
TEST(SetpointStream, AStepGivenOnceStillMovesAsAPlannedMove) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        Scenario step = builtinScenario("step");
        step.seed = seed;
        const RunMetrics m =
            computeMetrics(runClosedLoop(rig(), step, control::defaultControllerGains()), step);
        ASSERT_TRUE(m.settlingS) << seed;
        EXPECT_LE(*m.settlingS, 0.75) << seed;
        EXPECT_LE(m.overshootPct.value(), 3.0) << seed;
    }
}

// A dense stream along a straight line (10 cm in 2 s, a point every 20 ms) that ends: the ball
// comes to rest at the end. It passes the end by 8.2–8.3 mm on these seeds (the stream is
// known to have ended only once its next point is overdue, and the ball then stops from 5 cm/s
// within the move limits); the bar is a centimetre, and closing it is open work.
TEST(SetpointStream, ADenseLineThatEndsComesToRestAtItsEnd) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        Scenario line = startingOn(issueCircle(), seed);
        line.initialBall = {-0.05, 0.0, 0.0, 0.0};
        line.setpoints.clear();
        for (int k = 0; k <= 100; ++k)
            line.setpoints.push_back({0.02 * k, -0.05 + 0.001 * k, 0.0});
        line.durationS = 5.0;
        const SimRun run = runClosedLoop(rig(), line, control::defaultControllerGains());
        ASSERT_FALSE(run.fellAtS);
        double furthestM = -1.0;
        for (const SimSample& s : run.samples)
            furthestM = std::max(furthestM, s.ball.xM);
        std::printf("seed %llu: line ends at 50.0 mm, the ball reached %.2f mm, rests at %.2f mm\n",
                    static_cast<unsigned long long>(seed), furthestM * 1000,
                    run.samples.back().ball.xM * 1000);
        EXPECT_LT(furthestM - 0.05, 0.010) << seed;
        EXPECT_NEAR(run.samples.back().ball.xM, 0.05, 0.001) << seed;
    }
}

}  // namespace
}  // namespace ballplate::twin
