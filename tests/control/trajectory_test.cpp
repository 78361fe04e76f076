#include <gtest/gtest.h>

#include <cmath>

#include "ballplate/control/trajectory.hpp"

namespace ballplate::control {
namespace {

// Velocity and acceleration must be the derivatives of the position they come with.
void expectConsistentDerivatives(const TrajectorySpec& spec) {
    const double h = 1e-4;
    for (double t = 0.1; t < 2.0 * spec.periodS; t += 0.37) {
        const Setpoint a = trajectorySetpoint(spec, t - h);
        const Setpoint b = trajectorySetpoint(spec, t);
        const Setpoint c = trajectorySetpoint(spec, t + h);
        EXPECT_NEAR(b.vxMps, (c.xM - a.xM) / (2 * h), 1e-6) << t;
        EXPECT_NEAR(b.vyMps, (c.yM - a.yM) / (2 * h), 1e-6) << t;
        if (spec.kind != TrajectoryKind::Square) {
            EXPECT_NEAR(b.axMps2, (c.vxMps - a.vxMps) / (2 * h), 1e-5) << t;
            EXPECT_NEAR(b.ayMps2, (c.vyMps - a.vyMps) / (2 * h), 1e-5) << t;
        }
    }
}

TEST(Trajectory, CircleHasItsRadiusAndConsistentDerivatives) {
    const TrajectorySpec circle{TrajectoryKind::Circle, 0.01, -0.02, 0.05, 6.0};
    for (double t = 0.0; t < 6.0; t += 0.5) {
        const Setpoint s = trajectorySetpoint(circle, t);
        EXPECT_NEAR(std::hypot(s.xM - 0.01, s.yM + 0.02), 0.05, 1e-12);
    }
    expectConsistentDerivatives(circle);
}

TEST(Trajectory, FigureEightCrossesTheCentreTwicePerLap) {
    const TrajectorySpec eight{TrajectoryKind::FigureEight, 0.0, 0.0, 0.07, 8.0};
    EXPECT_NEAR(trajectorySetpoint(eight, 0.0).xM, 0.0, 1e-12);
    EXPECT_NEAR(trajectorySetpoint(eight, 4.0).xM, 0.0, 1e-12);
    EXPECT_NEAR(trajectorySetpoint(eight, 2.0).xM, 0.07, 1e-12);
    expectConsistentDerivatives(eight);
}

TEST(Trajectory, SquareRunsAlongItsSidesAtConstantSpeed) {
    const TrajectorySpec square{TrajectoryKind::Square, 0.0, 0.0, 0.04, 8.0};
    for (double t = 0.05; t < 8.0; t += 0.1) {
        const Setpoint s = trajectorySetpoint(square, t);
        EXPECT_NEAR(std::max(std::abs(s.xM), std::abs(s.yM)), 0.04, 1e-12) << t;
        EXPECT_NEAR(std::hypot(s.vxMps, s.vyMps), 4 * 0.08 / 8.0, 1e-12);
    }
    expectConsistentDerivatives(square);
}

TEST(Trajectory, HoldStaysPut) {
    const Setpoint s = trajectorySetpoint({TrajectoryKind::Hold, 0.03, 0.01, 0.05, 8.0}, 3.3);
    EXPECT_EQ(s.xM, 0.03);
    EXPECT_EQ(s.yM, 0.01);
    EXPECT_EQ(s.vxMps, 0.0);
}

TEST(Trajectory, NamesRoundTripAndUnknownNamesAreRefused) {
    for (auto kind : {TrajectoryKind::Hold, TrajectoryKind::Circle, TrajectoryKind::FigureEight,
                      TrajectoryKind::Square}) {
        EXPECT_EQ(trajectoryKindFromName(trajectoryKindName(kind)), kind);
    }
    EXPECT_THROW(trajectoryKindFromName("spiral"), std::invalid_argument);
}

TEST(Trajectory, ValidateRefusesImpossiblePaths) {
    EXPECT_NE((TrajectorySpec{TrajectoryKind::Circle, 0, 0, 0.5, 6}.validate()), "");
    EXPECT_NE((TrajectorySpec{TrajectoryKind::Circle, 0, 0, 0.05, 0.1}.validate()), "");
    EXPECT_EQ((TrajectorySpec{TrajectoryKind::Circle, 0, 0, 0.05, 6}.validate()), "");
}

}  // namespace
}  // namespace ballplate::control
