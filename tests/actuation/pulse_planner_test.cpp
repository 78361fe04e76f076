#include <gtest/gtest.h>

#include <cmath>

#include "../test_paths.hpp"
#include "ballplate/actuation/pulse_planner.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"

namespace ballplate::actuation {
namespace {

class Planner : public ::testing::Test {
  protected:
    config::RigConfig rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    kinematics::ReachableTilt reach = rig.reachableTilt();

    // The tilt error if each servo's pulse is rounded to its nearest tick on its own.
    double independentErrorRad(const kinematics::IkSolution& ik, const Pca9685Timing& pwm) {
        const kinematics::ServoMap map = rig.servoMap();
        kinematics::ServoAngles rounded{};
        for (int leg = 0; leg < 3; ++leg) {
            rounded[leg] = map.servoRadFor(
                leg, pwm.quantizedUs(map.pulseUsFor(leg, ik.servoRad[leg]).value()));
        }
        const auto pose = kinematics::solveFk(rig.geometry, rounded, &ik.pose).value();
        return std::hypot(pose.alphaRad - ik.pose.alphaRad, pose.betaRad - ik.pose.betaRad);
    }
};

TEST_F(Planner, JointRoundingLandsTheTiltCloserThanRoundingEachServo) {
    double jointSum = 0.0, independentSum = 0.0;
    int poses = 0;
    for (double a = -12.0; a <= 12.0; a += 0.7) {
        for (double b = -12.0; b <= 12.0; b += 0.7) {
            const auto ik = reach.solve({degToRad(a), degToRad(b)});
            ASSERT_TRUE(ik.ok());
            PulsePlanner planner(rig);  // fresh: horns centred in their play
            const auto plan = planner.plan(ik.value());
            ASSERT_TRUE(plan.ok());
            const double joint =
                std::hypot(plan.value().expectedTilt.alphaRad - ik.value().pose.alphaRad,
                           plan.value().expectedTilt.betaRad - ik.value().pose.betaRad);
            const double independent = independentErrorRad(ik.value(), planner.timing());
            // Independent rounding is one of the candidates; only the height tie-break may cost.
            EXPECT_LE(joint, independent + 1e-5);
            jointSum += joint;
            independentSum += independent;
            ++poses;
        }
    }
    std::printf("mean tilt error: joint %.4f deg, independent %.4f deg over %d poses\n",
                radToDeg(jointSum / poses), radToDeg(independentSum / poses), poses);
    // Measured: 0.090° against 0.123° mean (27 % closer); wider candidate sets gain nothing.
    EXPECT_LT(jointSum, 0.8 * independentSum);
}

TEST_F(Planner, ExpectedTiltIsWhatTheTicksReallyGive) {
    PulsePlanner planner(rig);
    const auto ik = reach.solve({degToRad(4.0), degToRad(-7.0)});
    const PulsePlan plan = planner.plan(ik.value()).value();
    const kinematics::ServoMap map = rig.servoMap();
    kinematics::ServoAngles angles{};
    for (int leg = 0; leg < 3; ++leg) {
        EXPECT_NEAR(plan.pulsesUs[leg], plan.ticks[leg] * planner.timing().tickUs(), 1e-9);
        angles[leg] = map.servoRadFor(leg, plan.pulsesUs[leg]);
    }
    const auto pose = kinematics::solveFk(rig.geometry, angles).value();
    EXPECT_NEAR(pose.alphaRad, plan.expectedTilt.alphaRad, 1e-9);
    EXPECT_NEAR(pose.betaRad, plan.expectedTilt.betaRad, 1e-9);
    EXPECT_NEAR(radToDeg(pose.alphaRad), 4.0, 0.1);
}

TEST_F(Planner, LeadsTheMotorByHalfThePlayInTheDirectionOfTravel) {
    PulsePlanner planner(rig);
    const auto low = reach.solve({0.0, 0.0}).value();
    const auto high = reach.solve({degToRad(5.0), 0.0}).value();  // servo 1 rises
    planner.plan(low);
    const PulsePlan rising = planner.plan(high).value();
    planner.plan(reach.solve({degToRad(10.0), 0.0}).value());
    const PulsePlan falling = planner.plan(high).value();  // same pose, reached from above
    const auto& servo = rig.servos[0];
    const double playUs = servo.backlashDeg * servo.usPerDeg + servo.deadBandUs;
    // Half the play and dead band up, then down: one full lead between, within a tick each.
    EXPECT_NEAR(rising.pulsesUs[0] - falling.pulsesUs[0], playUs, 2 * planner.timing().tickUs());
    EXPECT_NEAR(rising.expectedTilt.alphaRad, falling.expectedTilt.alphaRad, degToRad(0.15));
}

TEST_F(Planner, RefusesPosesOutsideThePulseRange) {
    PulsePlanner planner(rig);
    const auto ik = kinematics::solveExactIk(rig.geometry, {degToRad(20.0), degToRad(20.0)}, 0.10);
    ASSERT_TRUE(ik.ok());  // the geometry can, but servo 3 would need a pulse below its range
    const auto plan = planner.plan(ik.value());
    ASSERT_FALSE(plan.ok());
    EXPECT_NE(plan.error().find("servo 3"), std::string::npos) << plan.error();
}

// Trims are inside the plan: the pulse sent is the trimmed one, a whole number of ticks, and
// one that a trim would push past the servo's range is refused rather than clamped.
TEST_F(Planner, TrimsAreRoundedAndRangeCheckedWithThePulse) {
    const auto level = reach.solve({});
    ASSERT_TRUE(level.ok());
    PulsePlanner plain(rig);
    const auto untrimmed = plain.plan(level.value());
    ASSERT_TRUE(untrimmed.ok());
    PulsePlanner trimmed(rig);
    trimmed.setTrimsUs({30.0, 0.0, 0.0});
    const auto plan = trimmed.plan(level.value());
    ASSERT_TRUE(plan.ok());
    const double tickUs = plan.value().pulsesUs[0] / plan.value().ticks[0];
    EXPECT_NEAR(plan.value().pulsesUs[0] - untrimmed.value().pulsesUs[0], 30.0, tickUs);
    // The trim corrects a horn that sits off: the tilt the plan expects is still level.
    EXPECT_LT(std::hypot(plan.value().expectedTilt.alphaRad, plan.value().expectedTilt.betaRad),
              degToRad(0.15));

    const kinematics::ServoMap map = rig.servoMap();
    const auto& servo = map.calibration(0);
    const auto edge = reach.solve({degToRad(-15.0), 0.0});
    ASSERT_TRUE(edge.ok());
    const double pulse = map.pulseUsFor(0, edge.value().servoRad[0]).value();
    PulsePlanner pushed(rig);
    const double trimUs = pulse < 0.5 * (servo.pulseMinUs + servo.pulseMaxUs)
                              ? servo.pulseMinUs - pulse - 20.0
                              : servo.pulseMaxUs - pulse + 20.0;
    pushed.setTrimsUs({trimUs, 0.0, 0.0});
    const auto refused = pushed.plan(edge.value());
    EXPECT_FALSE(refused.ok());
}

}  // namespace
}  // namespace ballplate::actuation
