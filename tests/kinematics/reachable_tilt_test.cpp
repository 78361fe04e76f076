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

TEST_F(Reachable, TheSetIsNotASquare) {
    // The box corner (20°, 20°) would be 28.3° away; servo 3's pulse range cuts it short.
    const double diagonalDeg = radToDeg(reach.maxTiltRad(kPi / 4));
    EXPECT_LT(diagonalDeg, 28.0);
    EXPECT_GT(diagonalDeg, 20.0);
    EXPECT_FALSE(reach.reachable({degToRad(20.0), degToRad(20.0)}));
    EXPECT_NE(reach.solve({degToRad(20.0), degToRad(20.0)}).error().find("servo"),
              std::string::npos);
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
