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

}  // namespace
}  // namespace ballplate::hil
