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
        // Where a square's side meets an arc the acceleration steps: skip those instants.
        const bool atAJoin = std::abs(c.axMps2 - a.axMps2) + std::abs(c.ayMps2 - a.ayMps2) > 1e-3;
        if (!atAJoin) {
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

// Along its sides at constant speed, the corners arcs of v²/0.2 m/s² (8 mm at 4 cm/s): a lap
// still takes the period, and turning never asks more than 0.2 m/s² of the ball.
TEST(Trajectory, SquareRunsAlongItsSidesAtConstantSpeedAndTurnsOnArcs) {
    const TrajectorySpec square{TrajectoryKind::Square, 0.0, 0.0, 0.04, 8.0};
    const double radius = 0.04 * 0.04 / kCornerAccelerationMps2;
    const double length = 8 * 0.04 - 8 * radius + 2 * 3.14159265358979 * radius;
    double worstAccel = 0.0;
    int onSides = 0;
    for (double t = 0.05; t < 8.0; t += 0.01) {
        const Setpoint s = trajectorySetpoint(square, t);
        const double edge = std::max(std::abs(s.xM), std::abs(s.yM));
        EXPECT_LE(edge, 0.04 + 1e-12) << t;
        EXPECT_GE(edge, 0.04 - radius * (1 - std::sqrt(0.5)) - 1e-9) << t;
        onSides += std::abs(edge - 0.04) < 1e-12;
        EXPECT_NEAR(std::hypot(s.vxMps, s.vyMps), length / 8.0, 1e-12);
        worstAccel = std::max(worstAccel, std::hypot(s.axMps2, s.ayMps2));
    }
    EXPECT_GT(onSides, 600);  // most of the lap is straight
    EXPECT_LE(worstAccel,
              kCornerAccelerationMps2 * (length / 8.0 / 0.04) * (length / 8.0 / 0.04) + 1e-9);
    const Setpoint start = trajectorySetpoint(square, 0.0), lap = trajectorySetpoint(square, 8.0);
    EXPECT_NEAR(start.xM, lap.xM, 1e-12);
    expectConsistentDerivatives(square);
}

TEST(Trajectory, HoldStaysPut) {
    const Setpoint s = trajectorySetpoint({TrajectoryKind::Hold, 0.03, 0.01, 0.05, 8.0}, 3.3);
    EXPECT_EQ(s.xM, 0.03);
    EXPECT_EQ(s.yM, 0.01);
    EXPECT_EQ(s.vxMps, 0.0);
}

TEST(Trajectory, AnOutlineIsOneLapEvenlyInTime) {
    const TrajectorySpec circle{TrajectoryKind::Circle, 0.02, -0.01, 0.04, 6.0};
    const auto outline = trajectoryOutline(circle, 12);
    ASSERT_EQ(outline.size(), 12u);
    for (std::size_t i = 0; i < outline.size(); ++i) {
        const Setpoint at = trajectorySetpoint(circle, 0.5 * i);  // 6 s over 12 points
        EXPECT_DOUBLE_EQ(outline[i].xM, at.xM);
        EXPECT_DOUBLE_EQ(outline[i].yM, at.yM);
        EXPECT_NEAR(std::hypot(outline[i].xM - 0.02, outline[i].yM + 0.01), 0.04, 1e-12);
    }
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
