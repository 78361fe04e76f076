#include <gtest/gtest.h>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::kinematics {
namespace {

class ExactIk : public ::testing::Test {
  protected:
    config::RigConfig rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    ReachableTilt reach = rig.reachableTilt();
};

TEST_F(ExactIk, LevelPoseGivesTheSpecNeutralAngleOnAllServos) {
    const auto ik = solveExactIk(rig.geometry, {}, 0.10);
    ASSERT_TRUE(ik.ok());
    for (double angle : ik.value().servoRad)
        EXPECT_NEAR(radToDeg(angle), 30.74, 0.005);
}

TEST_F(ExactIk, EveryBallJointLiesInItsLegPlane) {
    const auto ik = solveExactIk(rig.geometry, {degToRad(12.0), degToRad(-7.0)}, 0.10);
    ASSERT_TRUE(ik.ok());
    const PlatePose& pose = ik.value().pose;
    for (int leg = 0; leg < kLegCount; ++leg) {
        const Eigen::Vector3d joint =
            pose.centre() + pose.rotation() * plateJointOnPlate(rig.geometry, leg);
        const Eigen::Vector3d inLeg = rotZ(-legAngleRad(leg)) * joint;
        EXPECT_NEAR(inLeg.x(), 0.0, 1e-12) << "leg " << leg + 1;
        const Eigen::Vector3d elbow = elbowJoint(rig.geometry, leg, ik.value().servoRad[leg]);
        EXPECT_NEAR((joint - elbow).norm(), rig.geometry.rodLengthM, 1e-12) << "leg " << leg + 1;
    }
}

// The acceptance bound of the foundation issue: 0.01° over every reachable pose of the box.
TEST_F(ExactIk, ForwardKinematicsReproducesTheCommandedNormalOverTheReachableBox) {
    int checked = 0;
    int withinLimit = 0;
    double worstDeg = 0.0;
    PlatePose previous{0, 0, 0, 0, 0, rig.geometry.neutralHeightM};
    for (double alphaDeg = -20.0; alphaDeg <= 20.0; alphaDeg += 1.0) {
        for (double betaDeg = -20.0; betaDeg <= 20.0; betaDeg += 1.0) {
            const Tilt tilt{degToRad(alphaDeg), degToRad(betaDeg)};
            withinLimit += tiltFromLevelRad(tilt) <= rig.tiltLimitRad ? 1 : 0;
            const auto ik = reach.solve(tilt);
            if (!ik)
                continue;
            const auto fk = solveFk(rig.geometry, ik.value().servoRad, &previous);
            ASSERT_TRUE(fk.ok()) << alphaDeg << ", " << betaDeg;
            const double errorDeg =
                radToDeg(angleBetweenRad(fk.value().normal(), tiltNormal(tilt)));
            worstDeg = std::max(worstDeg, errorDeg);
            EXPECT_NEAR(fk.value().heightM, 0.10, 1e-9);
            EXPECT_NEAR(fk.value().yawRad, ik.value().pose.yawRad, 1e-9);
            EXPECT_NEAR(fk.value().xM, ik.value().pose.xM, 1e-9);
            EXPECT_NEAR(fk.value().yM, ik.value().pose.yM, 1e-9);
            ++checked;
        }
    }
    EXPECT_LT(worstDeg, 0.01);
    // Of the box's 41 × 41 poses, those within 20° of level (about π/4 of them); the servos
    // reach every one.
    EXPECT_EQ(checked, withinLimit);
}

TEST_F(ExactIk, ParasiticShiftGrowsWithTilt) {
    // A 3RRS must shift its centre as it tilts; at α = 20° it is a few millimetres.
    const auto ik = solveExactIk(rig.geometry, {degToRad(20.0), 0.0}, 0.10);
    ASSERT_TRUE(ik.ok());
    EXPECT_NEAR(ik.value().pose.xM, 0.0, 1e-12);
    EXPECT_LT(ik.value().pose.yM, -0.002);
    EXPECT_GT(ik.value().pose.yM, -0.005);
}

TEST_F(ExactIk, OutOfReachPoseIsAnErrorNamingTheLeg) {
    const auto ik = solveExactIk(rig.geometry, {degToRad(10.0), 0.0}, 0.30);
    ASSERT_FALSE(ik.ok());
    EXPECT_NE(ik.error().find("leg 1"), std::string::npos) << ik.error();
    EXPECT_NE(ik.error().find("reach"), std::string::npos) << ik.error();
}

TEST_F(ExactIk, NonFiniteInputIsAnErrorNotNaN) {
    EXPECT_FALSE(solveExactIk(rig.geometry, {std::nan(""), 0.0}, 0.10).ok());
    EXPECT_FALSE(solveExactIk(rig.geometry, {0.0, 0.0}, INFINITY).ok());
    EXPECT_FALSE(solveFk(rig.geometry, {0.5, std::nan(""), 0.5}).ok());
}

TEST_F(ExactIk, ForwardKinematicsOfNeutralAnglesIsLevel) {
    const double neutral = degToRad(30.7383);
    const auto fk = solveFk(rig.geometry, {neutral, neutral, neutral});
    ASSERT_TRUE(fk.ok());
    EXPECT_NEAR(fk.value().alphaRad, 0.0, 1e-12);
    EXPECT_NEAR(fk.value().betaRad, 0.0, 1e-12);
    EXPECT_NEAR(fk.value().heightM, 0.10, 1e-4);
}

}  // namespace
}  // namespace ballplate::kinematics
