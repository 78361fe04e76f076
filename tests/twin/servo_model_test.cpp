#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include "../test_paths.hpp"
#include "ballplate/actuation/pca9685_timing.hpp"
#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/twin/ball_physics.hpp"
#include "ballplate/twin/digital_twin.hpp"
#include "ballplate/twin/servo_model.hpp"

namespace ballplate::twin {
namespace {

const kinematics::ServoCalibration kServo{0,     20.0,   1,   500.0, 2000.0 / 180.0,
                                          550.0, 2450.0, 0.5, 5.0};

double pulseFor(double servoDeg) {
    return kServo.pulseAtZeroDegUs + (kServo.hornLevelDeg + servoDeg) * kServo.usPerDeg;
}

double runFor(ServoModel& servo, double seconds) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds / 0.0005)); ++k)
        servo.advance(0.0005);
    return radToDeg(servo.hornRad());
}

TEST(ServoModel, SixtyDegreesTakeAboutPointSeventeenSeconds) {
    TwinParams params;
    params.servoBacklashDeg = 0.0;
    ServoModel servo(kServo, params, pulseFor(0.0));
    servo.receivePulse(pulseFor(60.0));
    double t = 0.0;
    while (radToDeg(servo.motorRad()) < 59.0 && t < 1.0) {
        servo.advance(0.0005);
        t += 0.0005;
    }
    // MG996R: 0.17 s per 60° at full speed, plus the servo's own slow-down near the target.
    EXPECT_GT(t, 0.16);
    EXPECT_LT(t, 0.20);
}

TEST(ServoModel, DeadBandIgnoresTinyPulseChanges) {
    TwinParams params;
    params.servoBacklashDeg = 0.0;
    ServoModel servo(kServo, params, pulseFor(30.0));
    servo.receivePulse(pulseFor(30.0) + 2.0);  // inside the 5 µs dead band
    EXPECT_DOUBLE_EQ(runFor(servo, 0.2), 30.0);
    servo.receivePulse(pulseFor(30.0) + 10.0);
    // It moves, and stops within half the dead band of the new target.
    EXPECT_NEAR(runFor(servo, 0.2), 30.0 + 10.0 / kServo.usPerDeg, 2.5 / kServo.usPerDeg + 1e-9);
}

TEST(ServoModel, BacklashSwallowsSmallReversals) {
    TwinParams params;
    params.servoDeadBandUs = 0.0;
    ServoModel servo(kServo, params, pulseFor(30.0));
    servo.receivePulse(pulseFor(35.0));
    const double up = runFor(servo, 0.3);
    EXPECT_NEAR(up, 35.0 - 0.25, 1e-6);  // the horn trails the motor by half the play
    servo.receivePulse(pulseFor(34.7));  // reverse by less than the 0.5° play
    EXPECT_NEAR(runFor(servo, 0.3), up, 1e-6);
    servo.receivePulse(pulseFor(34.0));  // reverse by more: the horn follows after the play
    EXPECT_NEAR(runFor(servo, 0.3), 34.0 + 0.25, 1e-6);
}

TEST(Pca9685Timing, FiftyHertzUsesPrescale121AndFourPointEightEightMicrosecondTicks) {
    const actuation::Pca9685Timing pwm(50.0, 25e6);
    EXPECT_EQ(pwm.prescale(), 121);
    EXPECT_NEAR(pwm.frequencyHz(), 25e6 / (4096.0 * 122), 1e-9);
    EXPECT_NEAR(pwm.tickUs(), 4.88, 0.005);
    EXPECT_EQ(pwm.ticksFor(1500.0), 307);
    EXPECT_NEAR(pwm.quantizedUs(1500.0), 1500.0, pwm.tickUs() / 2);
    EXPECT_EQ(pwm.ticksFor(1e9), 4095);
    EXPECT_EQ(pwm.ticksFor(std::nan("")), 0);
}

TEST(DigitalTwin, ServosOnlySeeNewPulsesAtTheNextPwmFrame) {
    const auto rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    DigitalTwin twin(rig, TwinParams{});
    twin.advanceTo(0.001);  // just after the frame at t = 0
    const auto before = twin.hornRad();
    auto pulses = twin.registerPulsesUs();
    for (double& p : pulses)
        p += 100.0;
    twin.writePulses(pulses);
    twin.advanceTo(twin.pwm().periodS() - 0.0005);
    EXPECT_EQ(twin.hornRad(), before);
    twin.advanceTo(twin.pwm().periodS() + 0.005);
    EXPECT_GT(twin.hornRad()[0], before[0]);
}

TEST(DigitalTwin, RegistersHoldWholeTicks) {
    const auto rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    DigitalTwin twin(rig, TwinParams{});
    twin.writePulses({1500.3, 1234.5, std::nan("")});
    const double tick = twin.pwm().tickUs();
    for (int i = 0; i < 2; ++i) {
        const double ticks = twin.registerPulsesUs()[i] / tick;
        EXPECT_NEAR(ticks, std::round(ticks), 1e-9);
    }
    EXPECT_TRUE(std::isfinite(twin.registerPulsesUs()[2]));  // NaN never reaches a register
}

TEST(TwinParams, BadValuesAreNamed) {
    TwinParams p;
    p.cameraFps = -1.0;
    EXPECT_NE(p.validate().find("camera_fps"), std::string::npos);
    const auto rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    EXPECT_THROW(DigitalTwin(rig, p), std::invalid_argument);
}

}  // namespace
}  // namespace ballplate::twin

namespace ballplate::twin {
namespace {

config::RigConfig shippedRig() {
    return config::loadRigConfig(testing::sourcePath("calib/rig.json"));
}

// Steps servo `slot`'s pulse by `deltaUs` and returns how far each real horn turned (degrees).
std::array<double, 3> hornTurnsFor(DigitalTwin& twin, int slot, double deltaUs) {
    twin.advanceTo(twin.timeS() + 0.5);
    const auto before = twin.hornRad();
    auto pulses = twin.registerPulsesUs();
    pulses[slot] += deltaUs;
    twin.writePulses(pulses);
    twin.advanceTo(twin.timeS() + 0.5);
    const auto after = twin.hornRad();
    return {radToDeg(after[0] - before[0]), radToDeg(after[1] - before[1]),
            radToDeg(after[2] - before[2])};
}

TEST(DigitalTwin, APulseMapOffByScaleAndOffsetTurnsTheHornByTheTrueMap) {
    const auto rig = shippedRig();
    TwinParams p;
    p.servoBacklashDeg = 0.0;
    p.servoDeadBandUs = 0.0;
    p.servoPulseScale = {1.0, 1.05, 1.0};
    p.servoPulseOffsetUs = {0.0, 15.0, 0.0};
    DigitalTwin twin(rig, p);
    twin.advanceTo(0.5);
    // At the neutral pulse the horn sits 15 µs of the true map lower than the file says.
    const auto& s = rig.servos[1];
    const double pulse = twin.registerPulsesUs()[1];
    const double trueDeg =
        (pulse - s.pulseAtZeroDegUs - 15.0) / (s.usPerDeg * 1.05) - s.hornLevelDeg;
    EXPECT_NEAR(radToDeg(twin.hornRad()[1]), trueDeg, 0.01);
    // A pulse step turns it by the step (as the PCA9685 rounds it) over the true µs per degree:
    // 105 µs → about 9°, not the file's 9.45°.
    const auto turns = hornTurnsFor(twin, 1, 105.0);
    const double stepUs = twin.registerPulsesUs()[1] - pulse;
    EXPECT_NEAR(turns[1], stepUs / (1.05 * s.usPerDeg), 0.02);
    EXPECT_NEAR(turns[0], 0.0, 1e-9);
}

TEST(DigitalTwin, ServosOnOtherChannelsGetTheirNeighboursPulsesUntilTheDriverIsTold) {
    const auto rig = shippedRig();
    TwinParams p;
    p.servoChannels = {1, 0, 2};
    p.servoReversed = {false, false, true};
    DigitalTwin twin(rig, p);
    // Servo 1's pulse goes to channel 0, where servo 2 is plugged in.
    auto turns = hornTurnsFor(twin, 0, 60.0);
    EXPECT_NEAR(turns[0], 0.0, 1e-9);
    EXPECT_GT(turns[1], 4.0);
    // Servo 3 is mounted the other way round: a longer pulse lowers its horn.
    turns = hornTurnsFor(twin, 2, 60.0);
    EXPECT_LT(turns[2], -4.0);
    // With the driver sending servo 1's pulse to channel 1, servo 1 moves.
    twin.setDriverChannels({1, 0, 2});
    turns = hornTurnsFor(twin, 0, 60.0);
    EXPECT_GT(turns[0], 4.0);
    EXPECT_NEAR(turns[1], 0.0, 1e-9);
}

TEST(DigitalTwin, AReversedServoStillLevelsAtTheFilesLevelPulse) {
    const auto rig = shippedRig();
    TwinParams p;
    p.servoReversed = {true, false, false};
    DigitalTwin twin(rig, p);
    twin.advanceTo(0.5);
    EXPECT_LT(radToDeg(std::abs(twin.platePose().alphaRad)), 0.5);
    EXPECT_LT(radToDeg(std::abs(twin.platePose().betaRad)), 0.5);
}

TEST(TwinParams, TheNewKnobsRoundTripThroughTheTwinFile) {
    TwinParams p;
    p.servoPulseScale = {1.0, 1.05, 0.98};
    p.servoPulseOffsetUs = {0.0, 15.0, -4.0};
    p.servoChannels = {2, 0, 1};
    p.servoReversed = {false, true, false};
    p.ballRollingFraction = 5.0 / 7.0;
    const TwinParams back = parseTwinParams(twinParamsJson(p), "twin.json");
    EXPECT_EQ(back.servoPulseScale, p.servoPulseScale);
    EXPECT_EQ(back.servoPulseOffsetUs, p.servoPulseOffsetUs);
    EXPECT_EQ(back.servoChannels, p.servoChannels);
    EXPECT_EQ(back.servoReversed, p.servoReversed);
    EXPECT_DOUBLE_EQ(back.ballRollingFraction, p.ballRollingFraction);
    TwinParams bad;
    bad.servoChannels = {1, 1, 2};
    EXPECT_NE(bad.validate().find("servo_channels"), std::string::npos);
    bad = {};
    bad.ballRollingFraction = 0.2;
    EXPECT_NE(bad.validate().find("ball_rolling_fraction"), std::string::npos);
    bad = {};
    bad.servoPulseScale[2] = 3.0;
    EXPECT_NE(bad.validate().find("servo_pulse_scale"), std::string::npos);
}

TEST(BallPhysics, ASolidBallRollsFasterThanAHollowOne) {
    PlateMotion tilted;
    tilted.rotation = Eigen::AngleAxisd(degToRad(5.0), Eigen::Vector3d::UnitY()).toRotationMatrix();
    const BallPhysics hollow(0.02, 0.0), solid(0.02, 0.0, 5.0 / 7.0);
    const double g = hollow.acceleration({}, tilted).x();
    EXPECT_NEAR(g, 0.6 * kGravityMps2 * std::sin(degToRad(5.0)), 1e-9);
    EXPECT_NEAR(solid.acceleration({}, tilted).x() / g, (5.0 / 7.0) / 0.6, 1e-9);
}

}  // namespace
}  // namespace ballplate::twin
