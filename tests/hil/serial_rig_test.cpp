// The serial rig (link thread, latest-setpoint mailbox, reconnect) against the simulated Uno.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <thread>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/link/firmware_link.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "simulated_uno.hpp"
#include "stable_port.hpp"

namespace ballplate::hil {
namespace {

using namespace std::chrono_literals;
constexpr double kTickUs = 1e6 * 122 / 25e6;

// A stable device name in front of the pty, as udev gives a board: replugging re-points it.
rig::SerialRigOptions quickOptions() {
    rig::SerialRigOptions o;
    o.bootWait = 1000ms;
    o.firstBackoff = 100ms;
    o.maxBackoff = 400ms;
    return o;
}

// A loop writing at 50 Hz: the rig re-sends its fresh setpoint at 100 Hz and the watchdog
// stays fed.
TEST(SerialRig, StreamsFreshSetpointsAndKeepsTheWatchdogFed) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    EXPECT_EQ(plate.health().firmwareVersion, link::shippedFirmwareVersion());
    const double start = uno.timeS();
    while (uno.timeS() < start + 1.0) {  // four watchdog periods
        plate.write({1300, 1400, 1500}, 0.0);
        std::this_thread::sleep_for(20ms);
    }
    const rig::RigHealth health = plate.health();
    EXPECT_EQ(health.alarm, 0);
    EXPECT_EQ(health.misses, 0u);
    EXPECT_TRUE(health.streaming);
    EXPECT_NEAR(static_cast<double>(health.setpointsSent), 100.0, 30.0);  // 100 Hz for 1 s
    EXPECT_GT(health.roundTripS, 0.0);
    EXPECT_NEAR(uno.pca().pulseUs(1), 1400.0, kTickUs / 2);
}

// A loop that stalls (a hung camera read) stops writing: after the freshness limit the rig
// stops re-sending, so the firmware's watchdog fires and eases the plate to level instead of
// holding it at its last tilt.
TEST(SerialRig, AStalledLoopLetsTheWatchdogLevelThePlate) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    for (int k = 0; k < 25; ++k) {
        plate.write({1300, 1300, 1300}, 0.0);
        std::this_thread::sleep_for(20ms);
    }
    ASSERT_NEAR(uno.pca().pulseUs(0), 1300.0, kTickUs / 2);
    const double stalledAt = uno.timeS();
    ASSERT_TRUE(waitOnUno(uno, 3.0, [&] { return plate.health().alarm != 0; }));
    const double alarmAfterS = uno.timeS() - stalledAt;
    EXPECT_EQ(plate.health().alarm, 1);  // the watchdog
    EXPECT_FALSE(plate.health().streaming);
    // 100 ms of freshness, then the 250 ms watchdog (minus the one period already under way).
    EXPECT_GT(alarmAfterS, 0.25);
    EXPECT_LT(alarmAfterS, 1.0);
    EXPECT_TRUE(
        waitOnUno(uno, 2.0, [&] { return std::abs(uno.pca().pulseUs(0) - 1086.0) < kTickUs; }))
        << "servo 1 at " << uno.pca().pulseUs(0) << " µs";
}

// The E-stop from another thread: the stop byte reaches the Uno's UART within a few ms of
// simulated time, ahead of the stream, and no setpoint follows it until the alarm is cleared.
TEST(SerialRig, EmergencyStopGoesOutAtOnceAndHoldsTheStream) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    std::atomic<bool> writing{true};
    std::thread loop([&] {
        while (writing) {
            plate.write({1300, 1300, 1300}, 0.0);
            std::this_thread::sleep_for(10ms);
        }
    });
    std::this_thread::sleep_for(300ms);
    const double pressedAt = uno.timeS();
    ASSERT_TRUE(plate.emergencyStop());
    ASSERT_TRUE(waitOnUno(uno, 1.0, [&] { return uno.stopByteCycle() != 0; }));
    EXPECT_LT(uno.stopByteCycle() / 16e6 - pressedAt, 0.020);
    ASSERT_TRUE(waitOnUno(uno, 1.0, [&] { return plate.health().alarm == 2; }));
    const auto sent = plate.health().setpointsSent;
    std::this_thread::sleep_for(200ms);
    EXPECT_EQ(plate.health().setpointsSent, sent);  // held while stopped
    EXPECT_EQ(plate.health().refused, 0u);
    plate.clearAlarm();
    EXPECT_TRUE(waitOnUno(uno, 2.0, [&] {
        return plate.health().alarm == 0 && plate.health().setpointsSent > sent + 5;
    }));
    writing = false;
    loop.join();
}

// The rig file implies the firmware's neutral pulses; a firmware that disagrees is reported
// on connect and, once the operator agrees, made to match and stored.
TEST(SerialRig, ComparesTheFirmwareWithTheRigFileAndWritesItOnRequest) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    config::RigConfig rig = config::loadRigConfig(BALLPLATE_SOURCE_DIR "/calib/rig.json");
    rig.servos[1].hornLevelDeg += 2.0;  // servo 2's horn sits 2° off: its level pulse moves
    rig::SerialRigOptions options = quickOptions();
    options.expectedSettings = rig::firmwareSettingsFor(rig);
    rig::SerialRig plate(uno.portPath(), options);
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    const auto mismatch = plate.health().settingsMismatch;
    ASSERT_EQ(mismatch.size(), 1u);
    EXPECT_EQ(mismatch[0].rfind("neu2: firmware 953, rig file ", 0), 0u) << mismatch[0];
    plate.writeExpectedSettings();
    EXPECT_TRUE(waitOnUno(uno, 3.0, [&] { return plate.health().settingsMismatch.empty(); }))
        << plate.health().lastError;
    plate.deactivate();
    link::FirmwareLink check(uno.portPath());
    EXPECT_TRUE(rig::compareFirmwareSettings(check, *options.expectedSettings).empty());
}

// Setpoints at 2 Hz starve the 250 ms watchdog: the firmware raises its alarm, the rig reports
// it, and the operator's clear reaches the firmware (until the starved watchdog trips again).
TEST(SerialRig, ReportsTheAlarmAndClearsIt) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRigOptions options = quickOptions();
    options.rateHz = 2.0;
    options.freshness = std::chrono::milliseconds(5000);
    rig::SerialRig plate(uno.portPath(), options);
    ASSERT_TRUE(plate.activate());
    plate.write({1300, 1400, 1500}, 0.0);
    auto waitFor = [&](auto done) { return waitOnUno(uno, 3.0, done); };
    const bool alarmed = waitFor([&] { return plate.health().alarm != 0; });
    ASSERT_TRUE(alarmed) << "sent " << plate.health().setpointsSent << " missed "
                         << plate.health().misses << " error '" << plate.health().lastError
                         << "' pca " << uno.pca().pulseUs(0);
    plate.clearAlarm();
    EXPECT_TRUE(waitFor([&] { return plate.health().alarm == 0; }));
}

TEST(SerialRig, NewerSetpointsReplaceOlderOnesNotYetSent) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate());
    for (int k = 0; k < 500; ++k)
        plate.write({1000.0 + k, 1500, 1500}, 0.0);  // far above 100 Hz
    std::this_thread::sleep_for(200ms);
    EXPECT_NEAR(uno.pca().pulseUs(0), 1499.0, kTickUs / 2);
    EXPECT_LT(plate.health().setpointsSent, 100u);  // no queue of 500 built up
}

TEST(SerialRig, DeactivateLevelsThePlate) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate());
    plate.write({1300, 1300, 1300}, 0.0);
    std::this_thread::sleep_for(200ms);
    plate.deactivate();
    std::this_thread::sleep_for(800ms);  // easing at about 1000 µs/s
    EXPECT_NEAR(uno.pca().pulseUs(0), 1086.0, kTickUs / 2);
    EXPECT_FALSE(plate.health().connected);
}

TEST(SerialRig, RefusesAFirmwareWhoseChannelsDifferFromTheRigFile) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRigOptions options = quickOptions();
    options.expectedChannels = std::array<int, 3>{3, 4, 5};
    rig::SerialRig plate(uno.portPath(), options);
    EXPECT_FALSE(plate.activate());
    EXPECT_NE(plate.health().lastError.find("channels 0,1,2"), std::string::npos)
        << plate.health().lastError;
    plate.write({1300, 1300, 1300}, 0.0);
    std::this_thread::sleep_for(100ms);
    EXPECT_NEAR(uno.pca().pulseUs(0), 1086.0, kTickUs / 2);  // nothing was sent
    plate.deactivate();  // stop its retries before another link opens the same port
    options.expectedChannels = std::array<int, 3>{0, 1, 2};
    rig::SerialRig matching(uno.portPath(), options);
    EXPECT_TRUE(matching.activate()) << matching.health().lastError;
}

TEST(SerialRig, AMissingPortIsReportedAndRetried) {
    rig::SerialRig plate("/dev/ttyACM-does-not-exist", quickOptions());
    EXPECT_FALSE(plate.activate());
    EXPECT_NE(plate.health().lastError.find("ttyACM-does-not-exist"), std::string::npos);
}

TEST(SerialRig, ReconnectsAfterAnUnplugAndCarriesOn) {
    StablePort port;
    auto uno = std::make_unique<SimulatedUno>(BALLPLATE_FIRMWARE_ELF);
    port.pointAt(uno->portPath());
    rig::SerialRig plate(port.path(), quickOptions());
    ASSERT_TRUE(plate.activate());
    plate.write({1250, 1250, 1250}, 0.0);
    std::this_thread::sleep_for(200ms);

    port.unplug();
    uno.reset();  // the board is gone: its pty closes under the link
    std::this_thread::sleep_for(500ms);
    EXPECT_FALSE(plate.health().connected);
    EXPECT_FALSE(plate.health().lastError.empty());

    uno = std::make_unique<SimulatedUno>(BALLPLATE_FIRMWARE_ELF);  // plugged in again
    port.pointAt(uno->portPath());
    waitOnUno(*uno, 2.0, [&] {
        plate.write({1350, 1350, 1350}, 0.0);  // the loop carries on writing meanwhile
        return plate.health().connected;
    });
    ASSERT_TRUE(plate.health().connected) << plate.health().lastError;
    EXPECT_EQ(plate.health().reconnects, 1u);
    for (int k = 0; k < 20; ++k) {
        plate.write({1350, 1350, 1350}, 0.0);
        std::this_thread::sleep_for(10ms);
    }
    EXPECT_NEAR(uno->pca().pulseUs(2), 1350.0, kTickUs / 2);
}

}  // namespace
}  // namespace ballplate::hil
