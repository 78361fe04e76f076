// Commissioning through the real link: the firmware on the simulated Uno drives the PCA9685,
// whose outputs move the twin's servos; the twin's rendered camera is the rig's camera.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <thread>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/rig/firmware_settings.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "plate_on_the_uno.hpp"
#include "simulated_uno.hpp"

namespace ballplate::hil {
namespace {

using namespace std::chrono_literals;

TEST(CommissionHil, ChecksLevelsAndTimesARigThroughTheFirmware) {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    const pipeline::TwinAssets assets = pipeline::loadTwinAssets();
    twin::TwinParams truth;
    truth.servoTrimErrorDeg = {1.0, -0.5, 0.3};
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRigOptions options;
    options.bootWait = 1000ms;
    options.expectedSettings = rig::firmwareSettingsFor(rig);
    rig::SerialRig serial(uno.portPath(), options);
    ASSERT_TRUE(serial.activate()) << serial.health().lastError;
    PlateOnTheUno camera(uno, rig, truth, assets);
    commission::PlateProbe probe(camera, serial, rig, assets.board, assets.camera,
                                 camera.levelReference());
    const auto report = commission::commissionRig(
        probe, rig,
        {commission::Step::ServoCheck, commission::Step::Level, commission::Step::Timing},
        serial.health().roundTripS);
    serial.deactivate();
    ASSERT_TRUE(report.succeeded()) << report.failure;
    EXPECT_TRUE(report.servoCheck->allRight());
    // The trims against the horns' true errors, less the part common to all three.
    const double mean =
        (truth.servoTrimErrorDeg[0] + truth.servoTrimErrorDeg[1] + truth.servoTrimErrorDeg[2]) /
        3.0;
    double foundMean = 0.0;
    std::array<double, 3> found{};
    for (int leg = 0; leg < 3; ++leg) {
        found[leg] = report.after.servos[leg].hornLevelDeg - rig.servos[leg].hornLevelDeg;
        foundMean += found[leg] / 3.0;
    }
    for (int leg = 0; leg < 3; ++leg) {
        EXPECT_NEAR(found[leg] - foundMean, truth.servoTrimErrorDeg[leg] - mean, 0.15)
            << "servo " << leg + 1;
    }
    // The link adds its own delay to the twin's: at least the 100 Hz stream's and the line's.
    const commission::RigTiming& t = *report.timing;
    std::cout << "through the firmware: " << 1000 * t.actuatorDeadTimeS << " ms to motion, "
              << 1000 * t.cameraLatencyS << " ms camera, " << t.slewDegPerS << " deg/s\n";
    EXPECT_NEAR(t.cameraLatencyS, truth.cameraLatencyS, 0.010);
    EXPECT_GT(t.actuatorDeadTimeS, 0.5 / truth.pwmFrequencyHz);
    EXPECT_LT(t.actuatorDeadTimeS, 0.060);
    EXPECT_NEAR(t.slewDegPerS, truth.servoSpeedDegPerS, 0.10 * truth.servoSpeedDegPerS);
    // Commissioning ends with the plate commanded level; deactivate() levelled it through the
    // firmware.
    EXPECT_TRUE(waitOnUno(uno, 1.0, [&] {
        return std::abs(uno.pca().pulseUs(rig.servos[0].channel) - 1086.0) < 5.0;
    }));
}

// Safety rule 3: waiting for the operator never feeds nothing. The person takes longer than
// the firmware's watchdog to put the ball down each time; the plate is held meanwhile, so no
// alarm fires and no setpoint is refused, and the ball's fit is a measurement, not a default.
TEST(CommissionHil, WaitingForThePersonKeepsThePlateHeld) {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    const pipeline::TwinAssets assets = pipeline::loadTwinAssets();
    const twin::TwinParams truth;
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRigOptions options;
    options.bootWait = 1000ms;
    rig::SerialRig serial(uno.portPath(), options);
    ASSERT_TRUE(serial.activate()) << serial.health().lastError;
    PlateOnTheUno camera(uno, rig, truth, assets);
    commission::PlateProbe probe(camera, serial, rig, assets.board, assets.camera,
                                 camera.levelReference());
    commission::Operator person;
    int placed = 0;
    person.placeBallAtCentre = [&] {
        const double from = uno.timeS();
        waitOnUno(uno, 1.0, [&] { return uno.timeS() > from + 0.6; });  // > the 250 ms watchdog
        camera.placeBall(0.0, 0.0);
        ++placed;
        return true;
    };
    const auto report = commission::commissionRig(probe, rig, {commission::Step::Ball},
                                                  serial.health().roundTripS, person);
    const rig::RigHealth health = serial.health();
    serial.deactivate();
    ASSERT_TRUE(report.succeeded()) << report.failure;
    EXPECT_GE(placed, 2);
    EXPECT_EQ(health.alarm, 0);
    EXPECT_EQ(health.refused, 0u);
    ASSERT_TRUE(report.ball.has_value());
    std::cout << "rolling fraction " << report.ball->rollingFraction << " (truth "
              << truth.ballRollingFraction << ")\n";
    EXPECT_NEAR(report.ball->rollingFraction, truth.ballRollingFraction, 0.1);
}

// Safety rule 2: the supervisor's stop reaches a commissioning run's own rig at once: the stop
// byte is on the wire within 20 ms of the Uno's time, the run ends saying so, the plate levels.
TEST(CommissionHil, TheSupervisorsStopReachesTheCommissioningRig) {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    const pipeline::TwinAssets assets = pipeline::loadTwinAssets();
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRigOptions options;
    options.bootWait = 1000ms;
    auto serial = std::make_shared<rig::SerialRig>(uno.portPath(), options);
    ASSERT_TRUE(serial->activate()) << serial->health().lastError;
    const auto seat = safety::Supervisor::global().open("commissioning");
    seat->hold(serial);
    EXPECT_EQ(seat->arming(), safety::Arming::Disarmed);
    PlateOnTheUno camera(uno, rig, twin::TwinParams{}, assets);
    commission::PlateProbe probe(camera, *serial, rig, assets.board, assets.camera,
                                 camera.levelReference());
    commission::Operator person;
    person.takeBallOff = [] { return true; };
    commission::CommissionReport report;
    std::thread run([&] {
        report = commission::commissionOnSeat(
            *seat, probe, rig, {commission::Step::ServoMaps, commission::Step::Timing},
            serial->health().roundTripS, person);
    });
    const int channel = rig.servos[0].channel;
    const double levelUs = uno.pca().pulseUs(channel);
    // Under way: the maps' sweep has moved servo 1 off level.
    EXPECT_TRUE(waitOnUno(uno, 20.0,
                          [&] { return std::abs(uno.pca().pulseUs(channel) - levelUs) > 20.0; }));
    EXPECT_EQ(seat->arming(), safety::Arming::Armed);
    const double pressedAt = uno.timeS();
    const auto outcomes = safety::Supervisor::global().stopAll("stopped by the operator (E-stop)");
    ASSERT_TRUE(waitOnUno(uno, 1.0, [&] { return uno.stopByteCycle() != 0; }));
    EXPECT_LT(uno.stopByteCycle() / 16e6 - pressedAt, 0.020);
    EXPECT_EQ(safety::describeStopFailures(outcomes), "");
    run.join();
    EXPECT_FALSE(report.succeeded());
    EXPECT_NE(report.failure.find("stopped"), std::string::npos) << report.failure;
    EXPECT_TRUE(
        waitOnUno(uno, 2.0, [&] { return std::abs(uno.pca().pulseUs(channel) - levelUs) < 2.0; }))
        << "servo 1 at " << uno.pca().pulseUs(channel);
    seat->release();
    serial->deactivate();
}

}  // namespace
}  // namespace ballplate::hil
