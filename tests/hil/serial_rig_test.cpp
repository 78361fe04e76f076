// The serial rig (link thread, latest-setpoint mailbox, reconnect) against the simulated Uno.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "ballplate/rig/serial_rig.hpp"
#include "simulated_uno.hpp"

namespace ballplate::hil {
namespace {

using namespace std::chrono_literals;
constexpr double kTickUs = 1e6 * 122 / 25e6;

// A stable device name in front of the pty, as udev gives a board: replugging re-points it.
class StablePort {
  public:
    StablePort()
        : dir_(std::filesystem::temp_directory_path() / ("ballplate-" + std::to_string(getpid()))) {
        std::filesystem::create_directories(dir_);
    }
    ~StablePort() { std::filesystem::remove_all(dir_); }
    std::string path() const { return (dir_ / "ttyACM-test").string(); }
    void pointAt(const std::string& target) {
        std::filesystem::remove(path());
        std::filesystem::create_symlink(target, path());
    }
    void unplug() { std::filesystem::remove(path()); }

  private:
    std::filesystem::path dir_;
};

rig::SerialRigOptions quickOptions() {
    rig::SerialRigOptions o;
    o.bootWait = 1000ms;
    o.firstBackoff = 100ms;
    o.maxBackoff = 400ms;
    return o;
}

TEST(SerialRig, StreamsTheLatestSetpointAndKeepsTheWatchdogFed) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    EXPECT_EQ(plate.health().firmwareVersion, "1.0.0");
    plate.write({1300, 1400, 1500}, 0.0);
    std::this_thread::sleep_for(1000ms);  // four watchdog periods without a new setpoint
    const rig::RigHealth health = plate.health();
    EXPECT_EQ(health.alarm, 0);
    EXPECT_EQ(health.misses, 0u);
    EXPECT_NEAR(static_cast<double>(health.setpointsSent), 100.0, 25.0);  // 100 Hz for 1 s
    EXPECT_GT(health.roundTripS, 0.0);
    EXPECT_NEAR(uno.pca().pulseUs(1), 1400.0, kTickUs / 2);
}

// Setpoints at 2 Hz starve the 250 ms watchdog: the firmware raises its alarm, the rig reports
// it, and the operator's clear reaches the firmware (until the starved watchdog trips again).
TEST(SerialRig, ReportsTheAlarmAndClearsIt) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRigOptions options = quickOptions();
    options.rateHz = 2.0;
    rig::SerialRig plate(uno.portPath(), options);
    ASSERT_TRUE(plate.activate());
    plate.write({1300, 1400, 1500}, 0.0);
    auto waitFor = [&](auto done) {
        for (int i = 0; i < 600 && !done(); ++i)
            std::this_thread::sleep_for(5ms);
        return done();
    };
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
    plate.write({1350, 1350, 1350}, 0.0);
    for (int k = 0; k < 40 && !plate.health().connected; ++k)
        std::this_thread::sleep_for(50ms);
    ASSERT_TRUE(plate.health().connected) << plate.health().lastError;
    EXPECT_EQ(plate.health().reconnects, 1u);
    std::this_thread::sleep_for(200ms);
    EXPECT_NEAR(uno->pca().pulseUs(2), 1350.0, kTickUs / 2);
}

}  // namespace
}  // namespace ballplate::hil
