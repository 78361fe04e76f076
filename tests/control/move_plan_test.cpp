// A fixed setpoint re-planned from where it is going, and fixed setpoints recognised as a stream.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ballplate/control/move_plan.hpp"
#include "ballplate/control/setpoint_stream.hpp"

namespace ballplate::control {
namespace {

constexpr MoveLimits kLimits = {1.0, 10.0, 0.015};

double speed(const Setpoint& s) {
    return std::hypot(s.vxMps, s.vyMps);
}

// A second click mid-move keeps the setpoint where it was going, at the speed and acceleration
// it had (the old plan restarted from rest there), and the plan ends at rest on the new target.
TEST(MovePlan, ANewTargetMidMoveKeepsTheMotionAndEndsAtRestOnIt) {
    MovePlan plan({0.0, 0.0}, {0.10, 0.0}, 0.0, kLimits);
    const double switchS = 0.2;
    const Setpoint before = plan.at(switchS);
    ASSERT_GT(speed(before), 0.05);
    plan.retarget({0.05, 0.05}, switchS, kLimits);
    const Setpoint after = plan.at(switchS);
    EXPECT_NEAR(after.xM, before.xM, 1e-12);
    EXPECT_NEAR(after.yM, before.yM, 1e-12);
    EXPECT_NEAR(after.vxMps, before.vxMps, 1e-12);
    EXPECT_NEAR(after.vyMps, before.vyMps, 1e-12);
    EXPECT_NEAR(after.axMps2, before.axMps2, 1e-9);
    EXPECT_EQ(plan.startS(), switchS);
    const Setpoint end = plan.at(plan.endS() + 1e-6);
    EXPECT_NEAR(end.xM, 0.05, 1e-9);
    EXPECT_NEAR(end.yM, 0.05, 1e-9);
    EXPECT_EQ(speed(end), 0.0);
    // Moves that ended are folded into the base: the far future stays at the target.
    plan.retarget({0.0, 0.0}, plan.endS() + 1.0, kLimits);
    EXPECT_NEAR(plan.at(plan.endS() + 1.0).xM, 0.0, 1e-9);
}

// From motion with no plan behind it, the setpoint carries on continuously, slows at the
// acceleration limit, never reverses before it stops, and then makes for the target.
TEST(MovePlan, FromMotionStopsWithinTheLimitsThenMakesForTheTarget) {
    const Setpoint moving{0.05, 0.0, 0.06, 0.0, 0.0, 0.0};
    const MovePlan plan = MovePlan::fromMotion(moving, {0.05, 0.0}, 1.0, kLimits);
    EXPECT_NEAR(plan.at(1.0).vxMps, 0.06, 1e-12);
    double furthest = 0.0, previousV = 0.06;
    bool stopped = false;
    for (double t = 1.0; t < plan.endS(); t += 0.001) {
        const Setpoint s = plan.at(t);
        furthest = std::max(furthest, s.xM);
        EXPECT_LE(std::hypot(s.axMps2, s.ayMps2), kLimits.maxAccelerationMps2 + 1e-9);
        if (!stopped && s.vxMps <= 0.0)
            stopped = true;
        if (!stopped) {
            EXPECT_LE(s.vxMps, previousV + 1e-9);  // slowing all the way to the stop
        }
        previousV = s.vxMps;
    }
    // It stops within what the limits allow: v²/2A plus the ramp of the acceleration.
    const double v = 0.06, a = kLimits.maxAccelerationMps2, j = kLimits.maxJerkMps3;
    EXPECT_LT(furthest - 0.05, v * v / (2 * a) + v * a / j);
    EXPECT_NEAR(plan.at(plan.endS()).xM, 0.05, 1e-9);
    EXPECT_THROW(MovePlan::fromMotion({std::nan(""), 0, 0, 0, 0, 0}, {0, 0}, 0, kLimits),
                 std::invalid_argument);
}

// The stopping distance the limits give is the one a stop from steady motion really takes, on
// both sides of the speed (a²/j) where the acceleration first reaches its limit.
TEST(MoveLimits, StoppingDistanceIsTheStopsOwn) {
    for (double v : {0.005, 0.02, 0.05, 0.128, 0.2, 0.4}) {
        const MovePlan plan = MovePlan::fromMotion({0, 0, v, 0, 0, 0}, {0, 0}, 0.0, kLimits);
        double furthest = 0.0;
        for (double t = 0.0; t < plan.endS(); t += 0.0005)
            furthest = std::max(furthest, plan.at(t).xM);
        // The stop is sampled every millisecond: within one step's travel, and 1 %.
        EXPECT_NEAR(kLimits.stoppingDistanceM(v), furthest, 0.01 * furthest + v * 0.001) << v;
    }
    EXPECT_EQ(kLimits.stoppingDistanceM(0.0), 0.0);
}

// Points every 50 ms along a circle become a stream after four, whose path carries the circle's
// velocity and its acceleration toward the centre; it stops flowing once a point is overdue,
// and a jump starts it afresh.
TEST(SetpointStream, PointsAlongACircleAreFollowedAsTheCircle) {
    SetpointStream stream;
    const double radius = 0.06, rate = 2.0;  // rad/s
    auto circle = [&](double t) {
        return PathPoint{radius * std::cos(rate * t), radius * std::sin(rate * t)};
    };
    for (int k = 0; k < 3; ++k)
        stream.note(circle(0.05 * k), 0.05 * k);
    EXPECT_FALSE(stream.flowing(0.10, 1.0 / 30));
    for (int k = 3; k < 8; ++k)
        stream.note(circle(0.05 * k), 0.05 * k);
    const double now = 0.36;
    ASSERT_TRUE(stream.flowing(now, 1.0 / 30));
    const Setpoint s = stream.at(now);
    EXPECT_NEAR(s.xM, circle(now).xM, 1e-6);
    EXPECT_NEAR(s.yM, circle(now).yM, 1e-6);
    EXPECT_NEAR(speed(s), radius * rate, 1e-6);
    EXPECT_NEAR(std::hypot(s.axMps2, s.ayMps2), radius * rate * rate, 1e-6);
    EXPECT_LT(s.axMps2 * s.xM + s.ayMps2 * s.yM, 0.0);  // toward the centre
    EXPECT_FALSE(stream.flowing(0.35 + 0.05 + 0.02 + 0.006, 1.0 / 30));
    stream.note({0.0, 0.0}, 0.40);  // 6 cm away: a jump
    EXPECT_FALSE(stream.flowing(0.40, 1.0 / 30));
    EXPECT_EQ(stream.last().xM, 0.0);
}

// Points along a line are followed as the line, at its speed.
TEST(SetpointStream, PointsAlongALineAreFollowedAsTheLine) {
    SetpointStream stream;
    for (int k = 0; k < 6; ++k)
        stream.note({0.001 * k, 0.0005 * k}, 0.02 * k);
    const Setpoint s = stream.at(0.11);
    EXPECT_NEAR(s.xM, 0.0055, 1e-9);
    EXPECT_NEAR(s.vxMps, 0.05, 1e-9);
    EXPECT_NEAR(s.vyMps, 0.025, 1e-9);
    EXPECT_EQ(s.axMps2, 0.0);
    EXPECT_EQ(stream.straightness(), 1.0);
}

// Points that jitter by half a millimetre about a line (a joystick, a tracker) fit some tight
// turn among any six; the stream takes them as the line, with no pull toward a centre, on 98 %
// of 200 draws (197 measured: the F tests pass chance turns about 1 % of the time). The same
// jitter about a 6 cm circle still shows the circle over the last half second of points, its
// radius within 10 % on nine in ten (189 measured).
TEST(SetpointStream, JitterIsNotTakenForATurn) {
    std::mt19937 draw(7);
    std::normal_distribution<double> jitter(0.0, 0.0005);
    int lines = 0, turns = 0, circles = 0;
    for (int trial = 0; trial < 200; ++trial) {
        SetpointStream line, circle;
        for (int k = 0; k < 25; ++k) {
            const double t = 0.02 * k;
            line.note({0.05 * t + jitter(draw), jitter(draw)}, t);
            const double angle = 2.0 * t;  // 12 cm/s round a 6 cm circle
            circle.note(
                {0.06 * std::cos(angle) + jitter(draw), 0.06 * std::sin(angle) + jitter(draw)}, t);
        }
        const Setpoint s = line.at(0.49);
        lines += line.straightness() == 1.0 && s.axMps2 == 0.0 && s.ayMps2 == 0.0;
        turns += std::isfinite(line.turnRadiusM());
        circles += std::abs(circle.turnRadiusM() - 0.06) < 0.006;
    }
    EXPECT_GE(lines, 196);
    EXPECT_LE(turns, 4);
    EXPECT_GE(circles, 180);
}

// How much a stream is a line: none for a turn of the plate's size, all for a metre's radius
// and more, in proportion between (a 62.5 cm turn is half of each).
TEST(SetpointStream, StraightnessGoesFromTurnsToLines) {
    auto along = [](double radius) {
        SetpointStream stream;
        for (int k = 0; k < 6; ++k) {
            const double angle = 0.002 * k / radius;  // 2 mm apart
            stream.note({radius * std::sin(angle), radius * (1.0 - std::cos(angle))}, 0.02 * k);
        }
        return stream;
    };
    EXPECT_EQ(along(0.06).straightness(), 0.0);
    EXPECT_EQ(along(0.25).straightness(), 0.0);
    EXPECT_NEAR(along(0.625).straightness(), 0.5, 0.01);
    EXPECT_EQ(along(1.5).straightness(), 1.0);
    EXPECT_NEAR(along(0.625).turnRadiusM(), 0.625, 1e-6);
}

}  // namespace
}  // namespace ballplate::control
