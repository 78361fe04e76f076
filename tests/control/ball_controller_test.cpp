#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/ball_controller.hpp"
#include "ballplate/control/move_planner.hpp"

namespace ballplate::control {
namespace {

class Controller : public ::testing::Test {
  protected:
    config::RigConfig rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    kinematics::ReachableTilt reach = rig.reachableTilt();

    BallController enabledPd(bool estimator = false) {
        EstimatorParams params;
        params.enabled = estimator;
        BallController c(
            reach, {PidGains{1.0, 0.0, 0.5, 0.0}, PidGains{1.0, 0.0, 0.5, 0.0}, true, {}}, params);
        c.enable({}, {}, {});
        return c;
    }
};

TEST_F(Controller, BallRightOfTheSetpointTipsThePlateToRollItLeft) {
    BallController c = enabledPd();
    c.update({true, 0.05, 0.0, 0.0, {}}, {}, 0.05);
    const ControlOutput out = c.update({true, 0.05, 0.0, 0.033, {}}, {}, 0.083);
    EXPECT_LT(out.tilt.betaRad, 0.0);  // −β tips +x up, so the ball rolls toward −x
    EXPECT_NEAR(out.tilt.alphaRad, 0.0, 1e-12);
}

TEST_F(Controller, BallAboveTheSetpointTipsThePlateToRollItDown) {
    BallController c = enabledPd();
    c.update({true, 0.0, 0.05, 0.0, {}}, {}, 0.05);
    const ControlOutput out = c.update({true, 0.0, 0.05, 0.033, {}}, {}, 0.083);
    EXPECT_GT(out.tilt.alphaRad, 0.0);  // +α lifts +y, so the ball rolls toward −y
    EXPECT_NEAR(out.tilt.betaRad, 0.0, 1e-12);
}

TEST_F(Controller, SaturatesOnTheReachableSetNotTheSquare) {
    EstimatorParams plain;
    plain.enabled = false;
    BallController c(reach, {PidGains{5.0, 0.0, 0.0, 0.0}, PidGains{5.0, 0.0, 0.0, 0.0}, true, {}},
                     plain);
    c.enable({}, {}, {});
    // Ball at (−x, +y) asks for +β and +α: the 45° direction, where servo 3's range cuts
    // the box corner off.
    c.update({true, -0.14, 0.14, 0.0, {}}, {}, 0.05);
    const ControlOutput out = c.update({true, -0.14, 0.14, 0.033, {}}, {}, 0.083);
    EXPECT_TRUE(out.saturated);
    EXPECT_TRUE(reach.reachable(out.tilt));
    const double magnitude = std::hypot(out.tilt.alphaRad, out.tilt.betaRad);
    const double direction = std::atan2(out.tilt.betaRad, out.tilt.alphaRad);
    EXPECT_NEAR(magnitude, reach.maxTiltRad(direction), 1e-5);
    EXPECT_LT(magnitude, degToRad(20.0) * std::sqrt(2.0) - degToRad(1.0));
}

TEST_F(Controller, NeverSendsNaNOrAnUnreachableTilt) {
    for (bool estimator : {false, true}) {
        BallController c = enabledPd(estimator);
        std::mt19937 random(7);
        std::uniform_real_distribution<double> position(-0.3, 0.3);
        double t = 0.0;
        for (int k = 0; k < 500; ++k) {
            t += 0.033;
            BallMeasurement m{k % 7 != 0, position(random), position(random), t, {}};
            if (k % 13 == 0)
                m.xM = std::nan("");
            if (k % 17 == 0)
                m.timeS = t - 1.0;  // out-of-order stamp
            const ControlOutput out = c.update(m, {position(random), 0.0}, t + 0.05);
            ASSERT_TRUE(std::isfinite(out.tilt.alphaRad) && std::isfinite(out.tilt.betaRad));
            ASSERT_TRUE(reach.reachable(out.tilt)) << k;
        }
    }
}

TEST_F(Controller, DisabledMeansLevel) {
    BallController c(reach, defaultControllerGains());
    const ControlOutput out = c.update({true, 0.1, 0.1, 0.0, {}}, {}, 0.05);
    EXPECT_EQ(out.tilt.alphaRad, 0.0);
    EXPECT_EQ(out.tilt.betaRad, 0.0);
}

TEST_F(Controller, EnableFromAManualTiltDoesNotMoveThePlate) {
    ControllerGains gains = defaultControllerGains();
    gains.x.kiRadPerMS = gains.y.kiRadPerMS = 0.5;
    EstimatorParams plain;
    plain.enabled = false;
    BallController c(reach, gains, plain);
    const kinematics::Tilt manual{degToRad(3.0), degToRad(-2.0)};
    const BallMeasurement ball{true, 0.02, -0.01, 0.0, {}};
    c.enable(manual, ball, {});
    const ControlOutput out = c.update({true, 0.02, -0.01, 0.033, {}}, {}, 0.083);
    // Only one step of integration separates the first output from the manual tilt.
    EXPECT_NEAR(out.tilt.alphaRad, manual.alphaRad, 0.5 * 0.02 * 0.033 + 1e-9);
    EXPECT_NEAR(out.tilt.betaRad, manual.betaRad, 0.5 * 0.02 * 0.033 + 1e-9);
}

TEST_F(Controller, LostBallHoldsTheIntegralTiltOnly) {
    ControllerGains gains = defaultControllerGains();
    gains.x.kiRadPerMS = gains.y.kiRadPerMS = 0.5;
    EstimatorParams plain;
    plain.enabled = false;
    BallController c(reach, gains, plain);
    c.enable({}, {true, 0.03, 0.0, 0.0, {}}, {});
    double t = 0.0;
    for (int k = 0; k < 30; ++k)
        c.update({true, 0.03, 0.0, t += 0.033, {}}, {}, t + 0.05);
    const ControlOutput lost = c.update({false, 0.0, 0.0, t += 0.033, {}}, {}, t + 0.05);
    const ControlOutput stillLost = c.update({false, 0.0, 0.0, t += 0.033, {}}, {}, t + 0.05);
    EXPECT_FALSE(lost.ballSeen);
    // About a second of a 3 cm error at Ki = 0.5 rad/(m·s): the integral leans toward −x.
    EXPECT_NEAR(lost.tilt.betaRad, -0.5 * 0.03 * 30 * 0.033, 0.002);
    EXPECT_DOUBLE_EQ(lost.tilt.betaRad, stillLost.tilt.betaRad);
}

// A ball kept near a still setpoint is held after 2 s within 1.5 mm, and the estimator's offset
// then drifts by the held share; a ball 2 mm out, a lost ball or a new target ends the hold at
// once, and a planned move is no hold until it has ended.
TEST_F(Controller, ABallKeptAtAStillSetpointIsHeldAndAnythingElseEndsTheHold) {
    ControllerGains gains = defaultControllerGains();
    BallController c(reach, gains);
    c.setMoveLimits(MoveLimits::forRig(degToRad(20.0), 353.0, 0.015));
    const Setpoint target{0.03, -0.02};
    c.enable({}, {true, 0.03, -0.02, 0.0, {}}, target);
    double t = 0.0;
    auto frame = [&](double xM, double yM, const Setpoint& to, bool seen = true) {
        t += 1.0 / 30.0;
        c.update({seen, xM, yM, t, {}}, to, t + 0.05);
    };
    while (t < 1.9) {
        frame(0.0305, -0.0205, target);
        EXPECT_FALSE(c.holding()) << t;
    }
    for (int k = 0; k < 6; ++k)
        frame(0.0305, -0.0205, target);
    EXPECT_TRUE(c.holding());
    frame(0.032, -0.0205, target);  // 2 mm out
    EXPECT_FALSE(c.holding());
    for (int k = 0; k < 70; ++k)
        frame(0.03, -0.02, target);
    EXPECT_TRUE(c.holding());
    frame(0.03, -0.02, target, false);
    EXPECT_FALSE(c.holding());
    // A new target 5 cm away is a planned move: the hold counts from its end, even with the
    // ball (somehow) at the target all along.
    const Setpoint next{-0.02, -0.02};
    frame(0.03, -0.02, next);
    ASSERT_TRUE(c.move().has_value());
    const double endS = c.move()->endS();
    ASSERT_GT(endS - t, 0.3);
    double heldAtS = 0.0;
    while (heldAtS == 0.0 && t < endS + 3.0) {
        frame(-0.02, -0.02, next);
        if (c.holding())
            heldAtS = t;
    }
    // A frame's time is its exposure, 50 ms before it is used, and the loops aim the lead
    // (30 ms) past that: the first frame at rest is within a frame of the end less both, and
    // 2 s of frames from it (to a frame: their times add up in floating point) is the hold.
    const double firstAtRestS = endS - 0.05 - c.setpointLeadS();
    EXPECT_GE(heldAtS, firstAtRestS + 2.0 - 1e-9);
    EXPECT_LE(heldAtS, firstAtRestS + 2.0 + 2.0 / 30.0 + 1e-9);
}

// The operator's limit bites inside the controller (so the PID's anti-windup and the
// estimator are told the tilt really sent): the output never exceeds it.
TEST_F(Controller, TheOperatorsTiltLimitIsAppliedInsideTheController) {
    BallController c(reach, {PidGains{1.0, 2.0, 0.5, 0.0}, PidGains{1.0, 2.0, 0.5, 0.0}, true, {}},
                     EstimatorParams{});
    c.setTiltLimit(degToRad(5.0));
    c.enable({}, {}, {});
    ControlOutput out;
    for (int k = 0; k < 90; ++k)  // 3 s far off the setpoint, on both axes
        out = c.update({true, 0.12, 0.10, k / 30.0, {}}, {}, k / 30.0 + 0.05);
    EXPECT_LE(kinematics::tiltFromLevelRad(out.tilt), degToRad(5.0) + 1e-9);
    EXPECT_TRUE(out.saturated);
    // Without the operator's limit the same ball asks for far more (the rig's own 20°).
    BallController free(reach,
                        {PidGains{1.0, 2.0, 0.5, 0.0}, PidGains{1.0, 2.0, 0.5, 0.0}, true, {}},
                        EstimatorParams{});
    free.enable({}, {}, {});
    ControlOutput unlimited;
    for (int k = 0; k < 90; ++k)
        unlimited = free.update({true, 0.12, 0.10, k / 30.0, {}}, {}, k / 30.0 + 0.05);
    EXPECT_GT(std::hypot(unlimited.tilt.alphaRad, unlimited.tilt.betaRad), degToRad(15.0));
}

TEST_F(Controller, CommandsTurnNoFasterThanTheGainsTiltRateLimit) {
    // A ball 12 cm off asks for the whole tilt at once; paced at 150 deg/s, 30 fps frames give
    // at most 5 deg a frame (the first frame after enabling too), in any direction.
    ControllerGains gains{PidGains{2.0, 0.0, 0.5, 0.0}, PidGains{2.0, 0.0, 0.5, 0.0}, true, {}};
    gains.tiltRateLimitRadPerS = degToRad(150.0);
    EstimatorParams plain;
    plain.enabled = false;
    BallController paced(reach, gains, plain);
    gains.tiltRateLimitRadPerS.reset();
    BallController free(reach, gains, plain);
    paced.enable({}, {}, {});
    free.enable({}, {}, {});
    kinematics::Tilt last{};
    double largestTurnRad = 0.0;
    ControlOutput out, unpaced;
    for (int k = 0; k < 30; ++k) {
        const double sign = k < 15 ? 1.0 : -1.0;  // then the ball is as far off the other way
        const BallMeasurement ball{true, sign * 0.12, sign * 0.05, k / 30.0, {}};
        out = paced.update(ball, {}, k / 30.0 + 0.05);
        unpaced = free.update(ball, {}, k / 30.0 + 0.05);
        largestTurnRad = std::max(largestTurnRad, std::hypot(out.tilt.alphaRad - last.alphaRad,
                                                             out.tilt.betaRad - last.betaRad));
        last = out.tilt;
        if (k == 0) {  // unpaced, the first command is already far past 5 deg
            EXPECT_GT(kinematics::tiltFromLevelRad(unpaced.tilt), degToRad(10.0));
        }
    }
    EXPECT_LE(largestTurnRad, degToRad(5.0) + 1e-9);
    EXPECT_GT(largestTurnRad, degToRad(4.9));  // the pace is what held it, not the gains
    EXPECT_TRUE(reach.reachable(out.tilt));
    // Paced, it still gets where it is asked, only later.
    EXPECT_NEAR(kinematics::tiltFromLevelRad(out.tilt), kinematics::tiltFromLevelRad(unpaced.tilt),
                degToRad(0.5));
}

TEST_F(Controller, ATiltRateLimitOutsideWhatServosDoIsRefused) {
    ControllerGains gains = defaultControllerGains();
    gains.tiltRateLimitRadPerS = degToRad(5.0);
    EXPECT_NE(gains.validate().find("tilt rate limit"), std::string::npos);
    gains.tiltRateLimitRadPerS = std::nan("");
    EXPECT_NE(gains.validate().find("tilt rate limit"), std::string::npos);
    gains.tiltRateLimitRadPerS = degToRad(353.0);
    EXPECT_EQ(gains.validate(), "");
}

TEST_F(Controller, ThesisGainsAreEnterableInOperatorUnits) {
    const ControllerGains thesis = thesisControllerGains();
    EXPECT_NEAR(thesis.x.kpDegPerCm(), 0.32, 1e-12);
    EXPECT_NEAR(thesis.x.kiDegPerCmS(), 0.09, 1e-12);
    EXPECT_NEAR(thesis.x.kdDegSPerCm(), 0.40, 1e-12);
    EXPECT_EQ(thesis.validate(), "");
    EXPECT_NO_THROW(BallController(reach, thesis));
}

TEST_F(Controller, InvalidGainsAreRefusedNamingTheAxis) {
    ControllerGains bad = defaultControllerGains();
    bad.y.kdRadSPerM = -1.0;
    EXPECT_NE(bad.validate().find("y axis"), std::string::npos);
    BallController c(reach, defaultControllerGains());
    EXPECT_THROW(c.setGains(bad), std::invalid_argument);
    EXPECT_EQ(c.gains().y.kdRadSPerM, defaultControllerGains().y.kdRadSPerM);
}

}  // namespace
}  // namespace ballplate::control
