#include <gtest/gtest.h>

#include <cmath>

#include "../test_paths.hpp"
#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/ball_controller.hpp"
#include "ballplate/control/move_planner.hpp"

namespace ballplate::control {
namespace {

constexpr MoveLimits kLimits = {1.0, 10.0, 0.015};

// The profile, sampled finely: it starts and ends at rest at its points, never exceeds the
// limits, its velocity is the derivative of its position and its acceleration of its velocity.
TEST(PlannedMove, GoesRestToRestWithinTheLimits) {
    for (double length : {0.002, 0.02, 0.1, 0.2}) {
        const PlannedMove move({0.05, 0.0}, {0.05 - length * 0.6, length * 0.8}, 1.0, kLimits);
        const Setpoint start = move.at(1.0), end = move.at(move.endS());
        EXPECT_NEAR(start.xM, 0.05, 1e-12);
        EXPECT_NEAR(end.xM, 0.05 - length * 0.6, 1e-12);
        EXPECT_NEAR(end.yM, length * 0.8, 1e-12);
        EXPECT_EQ(end.vxMps, 0.0);
        constexpr double dt = 1e-4;
        double worstRate = 0.0, worstAccel = 0.0;
        for (double t = 1.0 + dt; t < move.endS() - dt; t += dt) {
            const Setpoint a = move.at(t - dt), b = move.at(t + dt), m = move.at(t);
            const double speed = std::hypot(m.vxMps, m.vyMps);
            const double accel = std::hypot(m.axMps2, m.ayMps2);
            EXPECT_LE(accel, kLimits.maxAccelerationMps2 * (1 + 1e-9));
            worstRate = std::max(worstRate, std::abs((b.yM - a.yM) / (2 * dt) - m.vyMps));
            worstAccel = std::max(worstAccel, std::abs((b.vyMps - a.vyMps) / (2 * dt) - m.ayMps2));
            EXPECT_GE(speed, 0.0);
        }
        EXPECT_LT(worstRate, 1e-6) << length;
        EXPECT_LT(worstAccel, 1e-3) << length;  // the jerk's corners, over ±0.1 ms
    }
}

// A long move's peak speed is A·(r + h) and, the speed profile being symmetric, its distance
// that times half its duration 4r + 2h (r = A/J the ramp, h the hold): d = A(r + h)(2r + h).
// For 10 cm at 1 m/s², 10 m/s³: h = 0.1702 s, 0.7403 s in all (bang-bang alone: 0.632 s).
// Short moves never reach the acceleration limit.
TEST(PlannedMove, TakesTheTimeTheLimitsAllow) {
    const PlannedMove longMove({0.1, 0.0}, {0.0, 0.0}, 0.0, kLimits);
    const double r = 0.1, h = (-3.0 * r + std::sqrt(r * r + 4.0 * 0.1)) / 2.0;
    EXPECT_NEAR(longMove.durationS(), 4.0 * r + 2.0 * h, 1e-6);
    const PlannedMove shortMove({0.0, 0.0}, {0.001, 0.0}, 0.0, kLimits);
    double peak = 0.0;
    for (double t = 0.0; t < shortMove.durationS(); t += 1e-4)
        peak = std::max(peak, std::abs(shortMove.at(t).axMps2));
    EXPECT_LT(peak, 0.5 * kLimits.maxAccelerationMps2);
    // Twice the distance at full acceleration: about √2 times the time, never twice.
    const PlannedMove twice({0.2, 0.0}, {0.0, 0.0}, 0.0, kLimits);
    EXPECT_LT(twice.durationS(), 1.5 * longMove.durationS());
}

TEST(PlannedMove, BadLimitsAreRefused) {
    EXPECT_THROW(PlannedMove({0, 0}, {0.1, 0}, 0.0, MoveLimits{0.0, 10.0, 0.0}),
                 std::invalid_argument);
    EXPECT_THROW(PlannedMove({0, 0}, {0.1, 0}, 0.0, MoveLimits{kRollingAccelerationMps2, 1, 0}),
                 std::invalid_argument);
    EXPECT_THROW(PlannedMove({0, 0}, {std::nan(""), 0}, 0.0, kLimits), std::invalid_argument);
    const MoveLimits rig = MoveLimits::forRig(degToRad(20.0), 353.0, 0.015);
    EXPECT_EQ(rig.validate(), "");
    // Half the 20° limit for the move, a quarter of the servos' 353 °/s for its tilt rate.
    EXPECT_NEAR(rig.maxAccelerationMps2, kRollingAccelerationMps2 * std::sin(degToRad(10.0)), 1e-9);
    EXPECT_NEAR(rig.maxJerkMps3,
                kRollingAccelerationMps2 * std::cos(degToRad(10.0)) * degToRad(0.25 * 353.0), 1e-9);
}

// A bolder share takes more of the tilt for the move, at as much more of the servos' speed; the
// default share, or one that is no share, keeps the rig's limits.
TEST(MoveLimits, ABolderShareTakesMoreOfTheTiltAtAFasterTurn) {
    const MoveLimits rig = MoveLimits::forRig(degToRad(20.0), 353.0, 0.015);
    const MoveLimits bold = rig.withTiltShare(0.65);
    EXPECT_EQ(bold.validate(), "");
    EXPECT_NEAR(bold.maxAccelerationMps2, kRollingAccelerationMps2 * std::sin(degToRad(13.0)),
                1e-9);
    EXPECT_NEAR(bold.maxJerkMps3,
                kRollingAccelerationMps2 * std::cos(degToRad(13.0)) * degToRad(0.325 * 353.0),
                1e-9);
    EXPECT_EQ(bold.feedforwardLeadS, 0.015);
    for (double same : {kMoveTiltShare, 0.0, 1.0, std::nan("")}) {
        EXPECT_EQ(rig.withTiltShare(same).maxAccelerationMps2, rig.maxAccelerationMps2) << same;
        EXPECT_EQ(rig.withTiltShare(same).maxJerkMps3, rig.maxJerkMps3) << same;
    }
    EXPECT_LT(PlannedMove({0.1, 0.0}, {0.0, 0.0}, 0.0, bold).durationS(),
              PlannedMove({0.1, 0.0}, {0.0, 0.0}, 0.0, rig).durationS() - 0.05);
}

kinematics::ReachableTilt reach() {
    return config::loadRigConfig(testing::sourcePath("calib/rig.json")).reachableTilt();
}

// With move limits, a new fixed setpoint is approached along a planned move from where the ball
// was, its acceleration fed forward: the commands ramp toward the target at the move's tilt rate
// (a plain step asks Kp times the whole step at once) and stay within the feedforward's half of
// the tilt limit, plus the little the feedback adds while the ball is where the move starts.
TEST(BallController, ANewTargetBecomesAPlannedMoveFromTheBall) {
    BallController controller(reach(), defaultControllerGains());
    const MoveLimits limits = MoveLimits::forRig(degToRad(20.0), 353.0, 0.015);
    controller.setMoveLimits(limits);
    controller.enable({}, {}, {0.0, 0.0});
    double t = 0.0;
    ControlOutput out = controller.update({true, 0.1, 0.0, t, {}}, {0.0, 0.0}, t + 0.05);
    ASSERT_TRUE(controller.move());
    EXPECT_NEAR(controller.move()->to().xM, 0.0, 1e-12);
    EXPECT_NEAR(controller.move()->at(controller.move()->startS()).xM, 0.1, 1e-12);
    const double tiltRate = limits.maxJerkMps3 / kRollingAccelerationMps2;  // rad/s near level
    double previous = std::abs(out.tilt.betaRad);
    EXPECT_LT(out.tilt.betaRad, 0.0);  // toward −x
    for (int k = 1; k < 3; ++k) {
        t = k / 30.0;
        out = controller.update({true, 0.1, 0.0, t, {}}, {0.0, 0.0}, t + 0.05);
        EXPECT_LT(out.tilt.betaRad, 0.0);
        const double now = std::abs(out.tilt.betaRad);
        EXPECT_GT(now, previous);                                    // a ramp, not a step
        EXPECT_LT(now - previous, tiltRate / 30.0 + degToRad(1.0));  // at the move's rate
        EXPECT_LT(now, degToRad(10.0 + 2.0));
        previous = now;
    }
    const double duration = controller.move()->durationS();
    EXPECT_GT(duration, 0.4);
    EXPECT_LT(duration, 1.2);
    // The same target again plans nothing new; another one starts from where the move got to.
    const double firstStart = controller.move()->startS();
    controller.update({true, 0.1, 0.0, 0.1, {}}, {0.0, 0.0}, 0.15);
    EXPECT_EQ(controller.move()->startS(), firstStart);
    controller.update({true, 0.1, 0.0, 0.2, {}}, {0.05, 0.0}, 0.25);
    EXPECT_NEAR(controller.move()->to().xM, 0.05, 1e-12);
    EXPECT_LT(controller.move()->at(0.25).xM, 0.1);
    // Paths are never planned over.
    controller.update({true, 0.1, 0.0, 0.3, {}}, {0.02, 0.0, 0.1, 0.0, 0.0, 0.0}, 0.35);
    EXPECT_FALSE(controller.move());
}

// The feedforward may take a bolder move's share of the tilt, not only half: with no feedback
// gains and the ball where the move says, the command at the move's peak is its tilt, 13 deg of
// the 20 deg limit at 65 %, where the shipped share stops at 10 deg.
TEST(BallController, ABolderMovesFeedforwardTakesItsShareOfTheTilt) {
    const MoveLimits limits = MoveLimits::forRig(degToRad(20.0), 353.0, 0.015);
    auto peakTiltDeg = [&](double share) {
        ControllerGains gains = defaultControllerGains();
        gains.x = gains.y = PidGains{};
        gains.moveTiltShare = share;
        gains.moveTiltPerLoopDelayRad = degToRad(20.0);  // the servos' share binds, not the delay
        BallController controller(reach(), gains);
        controller.setMoveLimits(limits);
        controller.enable({}, {}, {0.0, 0.0});
        double peak = 0.0;
        double xM = 0.1;
        for (int k = 0; k < 60; ++k) {
            const double t = k / 30.0;
            const ControlOutput out = controller.update({true, xM, 0.0, t, {}}, {0.0, 0.0}, t);
            peak = std::max(peak, std::abs(out.tilt.betaRad));
            xM = controller.move()->at(t + 1.0 / 30.0).xM;
        }
        return radToDeg(peak);
    };
    EXPECT_NEAR(peakTiltDeg(kMoveTiltShare), 10.0, 0.3);
    EXPECT_NEAR(peakTiltDeg(0.65), 13.0, 0.3);
}

// A move is planned as gently as the loop's delay asks: its tilt turns at most 6° over one loop
// delay (camera latency and actuation), so with a 150 ms camera the same 10 cm move takes longer
// than with a 20 ms one, and a fast loop keeps the servos' quarter speed.
TEST(BallController, AMoveIsAsGentleAsTheLoopsDelayAsks) {
    const MoveLimits limits = MoveLimits::forRig(degToRad(20.0), 353.0, 0.015);
    const double feedforwardTilt = std::asin(limits.maxAccelerationMps2 / kRollingAccelerationMps2);
    auto tiltRateOf = [&](const MoveLimits& l) {
        return l.maxJerkMps3 / (kRollingAccelerationMps2 * std::cos(feedforwardTilt));
    };
    const double sixDeg = kMoveTiltPerLoopDelayRad;
    EXPECT_NEAR(tiltRateOf(limits.forLoopDelay(0.180, sixDeg)), sixDeg / 0.180, 1e-9);
    EXPECT_NEAR(tiltRateOf(limits.forLoopDelay(0.020, sixDeg)), tiltRateOf(limits), 1e-9);
    EXPECT_EQ(limits.forLoopDelay(0.180, sixDeg).maxAccelerationMps2, limits.maxAccelerationMps2);
    // A tilt per delay that is no number is the default, never an unlimited turn.
    EXPECT_NEAR(tiltRateOf(limits.forLoopDelay(0.180, std::nan(""))), sixDeg / 0.180, 1e-9);
    auto durationWith = [&](double latencyS, const ControllerGains& gains) {
        BallController controller(reach(), gains);
        controller.setMoveLimits(limits);
        controller.enable({}, {}, {0.0, 0.0});
        controller.update({true, 0.1, 0.0, 0.0, {}}, {0.0, 0.0}, latencyS);
        return controller.move()->durationS();
    };
    const double fast = durationWith(0.020, defaultControllerGains()),
                 slow = durationWith(0.150, defaultControllerGains());
    EXPECT_GT(slow, fast + 0.1);
    // The plan for the fast camera is the rig's own: the servos' quarter speed binds.
    EXPECT_NEAR(fast, PlannedMove({0.1, 0.0}, {0.0, 0.0}, 0.0, limits).durationS(), 1e-9);
    // Gains that ask for a gentler turn get a longer move, as the limits for that turn plan it.
    ControllerGains gentle = defaultControllerGains();
    gentle.moveTiltPerLoopDelayRad = degToRad(3.0);
    const double loopDelayS = 0.150 + BallController(reach(), gentle).setpointLeadS();
    EXPECT_NEAR(
        durationWith(0.150, gentle),
        PlannedMove({0.1, 0.0}, {0.0, 0.0}, 0.0, limits.forLoopDelay(loopDelayS, degToRad(3.0)))
            .durationS(),
        1e-6);
    EXPECT_GT(durationWith(0.150, gentle), slow + 0.05);
    // Gains that ask for bolder moves: their share of the tilt, then their turn per loop delay.
    ControllerGains bold = defaultControllerGains();
    bold.moveTiltShare = 0.65;
    bold.moveTiltPerLoopDelayRad = degToRad(8.0);
    const double quickDelayS = 0.080 + BallController(reach(), bold).setpointLeadS();
    EXPECT_NEAR(
        durationWith(0.080, bold),
        PlannedMove({0.1, 0.0}, {0.0, 0.0}, 0.0, bold.movesFor(limits, quickDelayS)).durationS(),
        1e-6);
    EXPECT_LT(durationWith(0.080, bold), durationWith(0.080, defaultControllerGains()) - 0.05);
}

TEST(BallController, WithoutMoveLimitsASetpointStillJumps) {
    BallController controller(reach(), defaultControllerGains());
    controller.enable({}, {}, {0.0, 0.0});
    controller.update({true, 0.1, 0.0, 0.0, {}}, {0.0, 0.0}, 0.05);
    EXPECT_FALSE(controller.move());
    EXPECT_THROW(controller.setMoveLimits(MoveLimits{-1.0, 1.0, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace ballplate::control
