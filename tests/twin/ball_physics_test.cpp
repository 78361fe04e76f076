#include <gtest/gtest.h>

#include <cmath>

#include "../test_paths.hpp"
#include "ballplate/actuation/pulse_planner.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/control/ball_estimator.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "ballplate/twin/ball_physics.hpp"
#include "ballplate/twin/digital_twin.hpp"

namespace ballplate::twin {
namespace {

BallState rollFor(double seconds, const PlateMotion& plate, BallState ball = {}) {
    const BallPhysics physics(0.02, 0.0);
    for (int k = 0; k < static_cast<int>(std::lround(seconds / 0.001)); ++k) {
        ball = physics.step(ball, plate, 0.001);
    }
    return ball;
}

// The thesis plant (calib/README.md): a hollow ball on a still plate tilted by θ rolls as p =
// (3/10)·g·sin θ·t².
TEST(BallPhysics, ConstantBetaRollsTheBallAlongPlusX) {
    const double beta = degToRad(4.0);
    PlateMotion plate;
    plate.rotation = kinematics::rotY(beta);
    const BallState ball = rollFor(1.0, plate);
    EXPECT_NEAR(ball.xM, 0.3 * kGravityMps2 * std::sin(beta) * 1.0, 1e-9);
    EXPECT_NEAR(ball.yM, 0.0, 1e-12);
}

TEST(BallPhysics, ConstantAlphaRollsTheBallAlongMinusY) {
    const double alpha = degToRad(4.0);
    PlateMotion plate;
    plate.rotation = kinematics::rotX(alpha);
    const BallState ball = rollFor(1.0, plate);
    EXPECT_NEAR(ball.yM, -0.3 * kGravityMps2 * std::sin(alpha) * 1.0, 1e-9);
    EXPECT_NEAR(ball.xM, 0.0, 1e-12);
}

// The thesis's centrifugal term p_x·β̇² (here for a plate turning about y), times 3/5.
TEST(BallPhysics, TurningPlateFlingsTheBallOutward) {
    const BallPhysics physics(0.02, 0.0);
    PlateMotion plate;
    plate.angularVelocity = {0.0, 2.0, 0.0};
    const Eigen::Vector2d a = physics.acceleration({0.10, 0.0, 0.0, 0.0}, plate);
    EXPECT_NEAR(a.x(), 0.6 * 4.0 * 0.10, 1e-12);
    EXPECT_NEAR(a.y(), 0.0, 1e-12);
}

TEST(BallPhysics, RollingDampingSlowsAFreeBall) {
    const BallPhysics physics(0.02, 0.5);
    const Eigen::Vector2d a = physics.acceleration({0.0, 0.0, 0.2, 0.0}, PlateMotion{});
    EXPECT_NEAR(a.x(), -0.5 * 0.2, 1e-12);
}

class TwinPhysics : public ::testing::Test {
  protected:
    config::RigConfig rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));

    // Plans from level to `tilt` as the loop does, so the planner knows each servo's travel.
    void tiltTo(DigitalTwin& twin, const kinematics::Tilt& tilt) {
        actuation::PulsePlanner planner(rig);
        const double h = rig.geometry.neutralHeightM;
        planner.plan(kinematics::solveExactIk(rig.geometry, {}, h).value());
        const auto ik = kinematics::solveExactIk(rig.geometry, tilt, h);
        twin.writePulses(planner.plan(ik.value()).value().pulsesUs);
    }
};

// The same law through the whole twin: planner, PCA9685 ticks, servos, linkage FK.
TEST_F(TwinPhysics, HeldTiltRollsTheBallAsThePlantSays) {
    DigitalTwin twin(rig, TwinParams{});
    tiltTo(twin, {0.0, degToRad(3.0)});
    twin.advanceTo(0.5);  // servos arrive and stop
    const double beta = twin.platePose().betaRad;
    // Ticks (about 0.1°) and the servos' dead band (±2.5 µs, about 0.15° of plate) allow this.
    EXPECT_NEAR(radToDeg(beta), 3.0, 0.25);
    twin.setBall({});
    const double start = twin.timeS();
    twin.advanceTo(start + 0.8);
    EXPECT_NEAR(twin.ball().xM, 0.3 * kGravityMps2 * std::sin(beta) * 0.8 * 0.8, 1e-6);
    EXPECT_TRUE(twin.ballOnPlate());
}

// The estimator's account of the plate turning under the ball (each command a tilt step that
// flings an off-centre ball outward and shifts it under its raised centre) against the twin's
// rigid-body physics, which knows nothing of steps: the ball at rest 10 cm out, the plate stepped
// 4° a frame out to 12° and back. Told of the turn, the prediction lands more than three times
// nearer the truth than the gravity-only one, in position and in velocity.
TEST_F(TwinPhysics, TheEstimatorForeseesWhatThePlatesTurnDoesToTheBall) {
    DigitalTwin twin(rig, TwinParams{});
    twin.setBall({0.10, 0.0, 0.0, 0.0});
    control::EstimatorParams told;
    told.ballRadiusM = rig.ballRadiusM;
    told.servoResponseS = TwinParams{}.servoResponseS;
    control::EstimatorParams gravityOnly = told;
    gravityOnly.servoResponseS = 0.0;
    gravityOnly.ballRadiusM = 0.0;
    const control::EstimatorTuning tuning;  // the loop's own prediction delay
    control::BallEstimator withTurn(told, tuning), without(gravityOnly, tuning);
    for (auto* e : {&withTurn, &without})
        e->measure({true, 0.10, 0.0, 0.0, {}});
    actuation::PulsePlanner planner(rig);
    const double h = rig.geometry.neutralHeightM;
    planner.plan(kinematics::solveExactIk(rig.geometry, {}, h).value());
    const double betasDeg[] = {-4, -8, -12, -8, -4, 0};
    for (int k = 0; k < 6; ++k) {
        const double t = k / 30.0;
        twin.advanceTo(t);
        const auto ik = kinematics::solveExactIk(rig.geometry, {0.0, degToRad(betasDeg[k])}, h);
        const actuation::PulsePlan plan = planner.plan(ik.value()).value();
        twin.writePulses(plan.pulsesUs);
        for (auto* e : {&withTurn, &without})
            e->commandSent(t, plan.expectedTilt);
    }
    twin.advanceTo(0.4);
    const double truthX = twin.ball().xM, truthV = twin.ball().vxMps;
    const control::EstimatedBall a = withTurn.predictAt(0.4), b = without.predictAt(0.4);
    std::printf(
        "after the turn: truth x %.2f mm v %.1f mm/s; told %.2f mm %.1f mm/s; gravity "
        "only %.2f mm %.1f mm/s\n",
        1000 * truthX, 1000 * truthV, 1000 * a.xM, 1000 * a.vxMps, 1000 * b.xM, 1000 * b.vxMps);
    EXPECT_LT(std::abs(a.xM - truthX), 0.3 * std::abs(b.xM - truthX));
    EXPECT_LT(std::abs(a.vxMps - truthV), 0.3 * std::abs(b.vxMps - truthV));
}

TEST_F(TwinPhysics, BallRollsOffTheEdgeAndTheTwinSaysWhen) {
    DigitalTwin twin(rig, TwinParams{});
    tiltTo(twin, {0.0, degToRad(5.0)});
    twin.advanceTo(0.5);
    const double beta = twin.platePose().betaRad;
    twin.setBall({0.10, 0.0, 0.0, 0.0});
    const double start = twin.timeS();
    twin.advanceTo(start + 2.0);
    ASSERT_FALSE(twin.ballOnPlate());
    const double expected = std::sqrt(0.05 / (0.3 * kGravityMps2 * std::sin(beta)));
    EXPECT_NEAR(*twin.fellAtS() - start, expected, 0.002);
}

TEST_F(TwinPhysics, StartsLevelAtTheNeutralPulses) {
    DigitalTwin twin(rig, TwinParams{});
    twin.advanceTo(0.2);
    // Rounding the neutral pulses to ticks leaves the plate a little off level, as on the rig.
    EXPECT_LT(std::abs(radToDeg(twin.platePose().alphaRad)), 0.25);
    EXPECT_LT(std::abs(radToDeg(twin.platePose().betaRad)), 0.25);
    EXPECT_NEAR(twin.platePose().heightM, 0.10, 0.001);
}

}  // namespace
}  // namespace ballplate::twin
