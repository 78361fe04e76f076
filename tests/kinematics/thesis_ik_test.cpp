#include <gtest/gtest.h>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::kinematics {
namespace {

RigGeometry rigGeometry() {
    return config::loadRigConfig(testing::sourcePath("calib/rig.json")).geometry;
}

double normalMissDeg(const RigGeometry& g, const Tilt& tilt) {
    const auto ik = solveThesisIk(g, tilt, 0.10);
    const auto fk = solveFk(g, ik.value().servoRad);
    return radToDeg(angleBetweenRad(fk.value().normal(), tiltNormal(tilt)));
}

// The thesis (calib/README.md): 30.74° on all three servos at zero tilt, h = 10 cm (values quoted
// to 0.01°).
TEST(ThesisIk, ReproducesTheNeutralAngle) {
    const auto ik = solveThesisIk(rigGeometry(), {}, 0.10);
    ASSERT_TRUE(ik.ok());
    for (double angle : ik.value().servoRad)
        EXPECT_NEAR(radToDeg(angle), 30.74, 0.005);
}

TEST(ThesisIk, ReproducesTheSpecAnglesAtAlphaTen) {
    const auto ik = solveThesisIk(rigGeometry(), {degToRad(10.0), 0.0}, 0.10);
    ASSERT_TRUE(ik.ok());
    EXPECT_NEAR(radToDeg(ik.value().servoRad[0]), 40.97, 0.005);
    EXPECT_NEAR(radToDeg(ik.value().servoRad[1]), 25.22, 0.005);
    EXPECT_NEAR(radToDeg(ik.value().servoRad[2]), 25.22, 0.005);
}

// Documents how far the planar method's real plate normal misses the commanded one
// (the thesis figures, quoted 0.4°, 0.9°, 1.5° and 1.0° to one decimal).
TEST(ThesisIk, PlateNormalMissesByTheAmountsInTheSpec) {
    const RigGeometry g = rigGeometry();
    EXPECT_NEAR(normalMissDeg(g, {degToRad(10.0), 0.0}), 0.4, 0.05);
    EXPECT_NEAR(normalMissDeg(g, {degToRad(15.0), 0.0}), 0.9, 0.05);
    EXPECT_NEAR(normalMissDeg(g, {degToRad(20.0), 0.0}), 1.5, 0.05);
    EXPECT_NEAR(normalMissDeg(g, {degToRad(14.0), degToRad(14.0)}), 1.0, 0.05);
}

TEST(ThesisIk, ExactMethodDiffersFromThePlanarOneWhereItMatters) {
    const RigGeometry g = rigGeometry();
    const Tilt tilt{degToRad(15.0), 0.0};
    const auto thesis = solveThesisIk(g, tilt, 0.10);
    const auto exact = solveExactIk(g, tilt, 0.10);
    EXPECT_GT(std::abs(radToDeg(thesis.value().servoRad[0] - exact.value().servoRad[0])), 0.5);
}

TEST(ThesisIk, UnreachablePoseIsAnErrorNotNaN) {
    const auto ik = solveThesisIk(rigGeometry(), {degToRad(10.0), 0.0}, 0.30);
    ASSERT_FALSE(ik.ok());
    EXPECT_NE(ik.error().find("discriminant"), std::string::npos);
}

}  // namespace
}  // namespace ballplate::kinematics
