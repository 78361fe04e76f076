#include <gtest/gtest.h>

#include <cmath>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"

namespace ballplate::kinematics {
namespace {

class Reachable : public ::testing::Test {
  protected:
    config::RigConfig rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    ReachableTilt reach = rig.reachableTilt();
};

TEST_F(Reachable, AlongAnAxisTheLimitIsTheConfiguredTwentyDegrees) {
    EXPECT_NEAR(radToDeg(reach.maxTiltRad(0.0)), 20.0, 1e-4);
    EXPECT_NEAR(radToDeg(reach.maxTiltRad(kPi / 2)), 20.0, 1e-4);
}

TEST_F(Reachable, TheLimitIsOnTheTiltFromLevelInEveryDirection) {
    for (double directionDeg = 0.0; directionDeg < 360.0; directionDeg += 15.0) {
        const double direction = degToRad(directionDeg);
        const double edge = reach.maxTiltRad(direction);
        const Tilt at{edge * std::cos(direction), edge * std::sin(direction)};
        EXPECT_LE(tiltFromLevelRad(at), rig.tiltLimitRad + 1e-12) << directionDeg;
        // The servos reach further than 20° all round, so the limit is what stops the ray.
        EXPECT_NEAR(radToDeg(tiltFromLevelRad(at)), 20.0, 1e-4) << directionDeg;
    }
    // 20° about each axis at once is 28° from level.
    const auto corner = reach.solve({degToRad(20.0), degToRad(20.0)});
    ASSERT_FALSE(corner.ok());
    EXPECT_NE(corner.error().find("from level"), std::string::npos) << corner.error();
}

TEST_F(Reachable, UnderAWiderLimitTheServosCutTheDiagonalShort) {
    ReachableTilt wide(rig.geometry, rig.servoMap(), degToRad(35.0), rig.geometry.neutralHeightM);
    // (20°, 20°) is 28° from level, inside 35°; servo 3's pulse range refuses it.
    const auto corner = wide.solve({degToRad(20.0), degToRad(20.0)});
    ASSERT_FALSE(corner.ok());
    EXPECT_NE(corner.error().find("servo"), std::string::npos) << corner.error();
    EXPECT_LT(radToDeg(wide.maxTiltRad(kPi / 4)), 28.0);
}

TEST(TiltFromLevel, IsTheAngleOfTheNormalAndTheLimitScalesAlongTheRay) {
    const Tilt t{degToRad(12.0), degToRad(-9.0)};
    EXPECT_NEAR(tiltFromLevelRad(t), angleBetweenRad(tiltNormal(t), Eigen::Vector3d::UnitZ()),
                1e-12);
    const Tilt limited = limitTiltFromLevel(t, degToRad(10.0));
    EXPECT_NEAR(radToDeg(tiltFromLevelRad(limited)), 10.0, 1e-9);
    EXPECT_LE(tiltFromLevelRad(limited), degToRad(10.0));
    EXPECT_NEAR(limited.betaRad / limited.alphaRad, t.betaRad / t.alphaRad, 1e-12);
    const Tilt inside = limitTiltFromLevel(t, degToRad(30.0));
    EXPECT_EQ(inside, t);
}

TEST_F(Reachable, EdgeFoundByBisectionIsReachableAndJustBeyondIsNot) {
    for (double directionDeg = 0.0; directionDeg < 360.0; directionDeg += 17.0) {
        const double direction = degToRad(directionDeg);
        const double edge = reach.maxTiltRad(direction);
        const Tilt at{edge * std::cos(direction), edge * std::sin(direction)};
        const double beyond = edge + 1e-5;
        const Tilt past{beyond * std::cos(direction), beyond * std::sin(direction)};
        EXPECT_TRUE(reach.reachable(at)) << directionDeg;
        EXPECT_FALSE(reach.reachable(past)) << directionDeg;
    }
}

TEST_F(Reachable, ClampKeepsTheDirectionAndLandsInsideTheSet) {
    const Tilt wanted{degToRad(30.0), degToRad(25.0)};
    const Tilt clamped = reach.clamp(wanted);
    EXPECT_TRUE(reach.reachable(clamped));
    EXPECT_NEAR(std::atan2(clamped.betaRad, clamped.alphaRad),
                std::atan2(wanted.betaRad, wanted.alphaRad), 1e-12);
    const Tilt inside{degToRad(3.0), degToRad(-4.0)};
    EXPECT_DOUBLE_EQ(reach.clamp(inside).alphaRad, inside.alphaRad);
    EXPECT_DOUBLE_EQ(reach.clamp(inside).betaRad, inside.betaRad);
}

TEST_F(Reachable, NaNTiltClampsToLevel) {
    const Tilt clamped = reach.clamp({std::nan(""), 0.1});
    EXPECT_EQ(clamped.alphaRad, 0.0);
    EXPECT_EQ(clamped.betaRad, 0.0);
}

}  // namespace
}  // namespace ballplate::kinematics
