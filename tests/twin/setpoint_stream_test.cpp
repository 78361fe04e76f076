// Setpoints that arrive one after another (a program, a joystick, clicks in quick succession),
// run through the whole closed loop on the twin: a stream is followed as its path is, a step
// given once moves as it always did, and a stream that stops does not carry the ball past its
// end.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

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
// the rig-and-rate draws they are followed within 1.5 × the path's error there. 24 rigs (72
// draws: 68 within, 94 %; 114 of 120 on 40 rigs): on 12 rigs one draw moves the share by 3 %,
// and the share sat at the bar by chance (33 and 32 of 36).
TEST(SetpointStream, ACircleFedAsPointsIsFollowedOnDrawnRigs) {
    int runs = 0, within = 0;
    for (const TwinParams& drawn : drawTwins(24, 29)) {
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
    ASSERT_GE(runs, 48);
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

// A 10 cm line from 5 cm short of the centre, along `angleRad`, sent as points every `everyS`
// at `speedMps`, or (when `everyS` is 0) as its end given once.
struct Line {
    double speedMps, everyS, angleRad;
    double dx() const { return std::cos(angleRad); }
    double dy() const { return std::sin(angleRad); }
};
constexpr double kLineM = 0.10;

Scenario along(const Line& line, std::uint64_t seed) {
    Scenario s = startingOn(issueCircle(), seed);
    const double x0 = -0.05 * line.dx(), y0 = -0.05 * line.dy();
    s.initialBall = {x0, y0, 0.0, 0.0};
    s.setpoints.clear();
    const double sentS = kLineM / line.speedMps;
    if (line.everyS <= 0.0) {
        s.setpoints.push_back({0.0, x0 + kLineM * line.dx(), y0 + kLineM * line.dy()});
    } else {
        const int points = static_cast<int>(std::round(sentS / line.everyS));
        for (int k = 0; k <= points; ++k) {
            const double d = std::min(kLineM, line.speedMps * line.everyS * k);
            s.setpoints.push_back({line.everyS * k, x0 + d * line.dx(), y0 + d * line.dy()});
        }
    }
    s.durationS = sentS + 3.0;
    return s;
}

// How far the ball went past the line's end, along the line.
double passedEndM(const SimRun& run, const Line& line) {
    const double x0 = -0.05 * line.dx(), y0 = -0.05 * line.dy();
    double furthestM = -1.0;
    for (const SimSample& s : run.samples)
        furthestM =
            std::max(furthestM, (s.ball.xM - x0) * line.dx() + (s.ball.yM - y0) * line.dy());
    return furthestM - kLineM;
}

// The issue's test: a dense stream along a straight line (10 cm in 2 s, a point every 20 ms)
// that ends does not carry the ball past its end: it stays within the 5 mm band a step settles
// in (2.7-3.6 mm past on these seeds; 8.2 mm when the stream was followed in time up to its
// end) and comes to rest on it. Its end is known only once the next point is overdue, and the
// setpoint then needs its stopping distance: a line is followed that much behind its points.
TEST(SetpointStream, ADenseLineThatEndsComesToRestAtItsEnd) {
    const Line line{0.05, 0.02, 0.0};
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const SimRun run =
            runClosedLoop(rig(), along(line, seed), control::defaultControllerGains());
        ASSERT_FALSE(run.fellAtS);
        std::printf(
            "seed %llu: line ends at 50.0 mm, the ball passed it by %.2f mm, rests at "
            "%.2f mm\n",
            static_cast<unsigned long long>(seed), passedEndM(run, line) * 1000,
            run.samples.back().ball.xM * 1000);
        EXPECT_LT(passedEndM(run, line), 0.005) << seed;
        EXPECT_NEAR(run.samples.back().ball.xM, 0.05, 0.001) << seed;
    }
}

// The same over rigs drawn from the tuning population, lines at 3, 5 and 10 cm/s sent every 20,
// 50 and 100 ms in different directions: nine in ten stay within the 5 mm band past the end
// (72 of 72 measured; 14 of 72 when streams were followed in time up to their end), and the median
// passes the end by less than the same line's end given once, as one planned move, does there.
TEST(SetpointStream, LinesThatEndStayNearTheirEndOnDrawnRigs) {
    std::vector<double> streamedM, plannedM;
    int angle = 0;
    for (const TwinParams& drawn : drawTwins(8, 31)) {
        for (double speedMps : {0.03, 0.05, 0.10})
            for (double everyS : {0.020, 0.050, 0.100}) {
                const Line line{speedMps, everyS, 0.9 * angle++};
                Scenario stream = along(line, 1);
                stream.twin = drawn;
                const SimRun streamed =
                    runClosedLoop(rig(), stream, control::defaultControllerGains());
                ASSERT_FALSE(streamed.fellAtS) << describeDrawnTwin(drawn);
                streamedM.push_back(passedEndM(streamed, line));
                Scenario once = along({speedMps, 0.0, line.angleRad}, 1);
                once.twin = drawn;
                const SimRun planned =
                    runClosedLoop(rig(), once, control::defaultControllerGains());
                ASSERT_FALSE(planned.fellAtS) << describeDrawnTwin(drawn);
                plannedM.push_back(passedEndM(planned, line));
            }
    }
    auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    };
    const auto within =
        std::count_if(streamedM.begin(), streamedM.end(), [](double m) { return m <= 0.005; });
    std::printf(
        "lines that end: %d of %zu within 5 mm past the end; median %.2f mm past it, "
        "%.2f mm given once as a planned move; worst %.2f mm\n",
        static_cast<int>(within), streamedM.size(), 1000 * median(streamedM),
        1000 * median(plannedM), 1000 * *std::max_element(streamedM.begin(), streamedM.end()));
    EXPECT_GE(within, 0.9 * streamedM.size());
    EXPECT_LE(median(streamedM), median(plannedM));
}

// Points that jitter by half a millimetre (a joystick, a program that tracks something) along
// the line and the circle, at 20 and 50 ms, three seeds: neither drops the ball nor swings the
// plate. Each six fit some tight turn, which once fed forward its pull toward a centre that
// flipped with every point: the line dropped the ball on one seed and strayed 4-10 mm sideways
// on the rest, the circle ran 70 mm off at 20 ms. Now the line strays 0.4-0.8 mm sideways and
// passes its end by 1.9-2.7 mm; the circle is within 1.5 x the exact path's error (1.4-1.6 mm).
TEST(SetpointStream, PointsThatJitterAreFollowedWithoutSwingingThePlate) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const SimRun path =
            runClosedLoop(rig(), circleAs(0.0, seed), control::defaultControllerGains());
        const double pathMm = rmsFromTheCircleMm(path);
        for (double everyS : {0.020, 0.050}) {
            std::mt19937 draw(static_cast<unsigned>(seed));
            std::normal_distribution<double> jitter(0.0, 0.0005);
            auto jitterPoints = [&](Scenario& s) {
                for (SetpointChange& p : s.setpoints) {
                    p.xM += jitter(draw);
                    p.yM += jitter(draw);
                }
            };
            const Line line{0.05, everyS, 0.0};
            Scenario straight = along(line, seed);
            jitterPoints(straight);
            const SimRun onLine = runClosedLoop(rig(), straight, control::defaultControllerGains());
            ASSERT_FALSE(onLine.fellAtS) << seed << ", every " << everyS;
            double sideways2 = 0.0;
            for (const SimSample& s : onLine.samples)
                sideways2 += s.ball.yM * s.ball.yM / onLine.samples.size();
            Scenario round = circleAs(everyS, seed);
            jitterPoints(round);
            const SimRun onCircle = runClosedLoop(rig(), round, control::defaultControllerGains());
            ASSERT_FALSE(onCircle.fellAtS) << seed << ", every " << everyS;
            std::printf(
                "seed %llu, every %.0f ms: the line strays %.2f mm sideways and is passed "
                "by %.2f mm; the circle %.2f mm RMS (as a path %.2f)\n",
                static_cast<unsigned long long>(seed), everyS * 1000, 1000 * std::sqrt(sideways2),
                1000 * passedEndM(onLine, line), rmsFromTheCircleMm(onCircle), pathMm);
            EXPECT_LT(std::sqrt(sideways2), 0.0015) << seed << ", every " << everyS;
            EXPECT_LT(passedEndM(onLine, line), 0.005) << seed << ", every " << everyS;
            EXPECT_LE(rmsFromTheCircleMm(onCircle), 1.5 * pathMm) << seed << ", every " << everyS;
        }
    }
}

}  // namespace
}  // namespace ballplate::twin
