// The serial rig (link thread, latest-setpoint mailbox, reconnect) against the simulated Uno.
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <thread>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/link/firmware_link.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "bp_protocol.h"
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

// A loop writing `pulsesUs` to `plate` every 10 ms on its own thread, stopped and joined
// however the test ends (an ASSERT leaving early included).
class WritingLoop {
  public:
    WritingLoop(rig::SerialRig& plate, std::array<double, 3> pulsesUs)
        : thread_([this, &plate, pulsesUs] {
              while (writing_) {
                  plate.write(pulsesUs, 0.0);
                  std::this_thread::sleep_for(10ms);
              }
          }) {}
    ~WritingLoop() {
        writing_ = false;
        thread_.join();
    }

  private:
    std::atomic<bool> writing_{true};
    std::thread thread_;
};

// A loop writing at 50 Hz: the rig re-sends its fresh setpoint at 100 Hz and the watchdog
// stays fed.
TEST(SerialRig, StreamsFreshSetpointsAndKeepsTheWatchdogFed) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    EXPECT_EQ(plate.health().firmwareVersion, link::shippedFirmwareVersion());
    const double start = uno.timeS();
    const auto wallStart = std::chrono::steady_clock::now();
    const auto sentBefore = plate.health().setpointsSent;
    while (uno.timeS() < start + 1.0) {  // four watchdog periods of the Uno's time
        plate.write({1300, 1400, 1500}, 0.0);
        std::this_thread::sleep_for(20ms);
    }
    const rig::RigHealth health = plate.health();
    const double wallS =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    EXPECT_EQ(health.alarm, 0);
    EXPECT_EQ(health.misses, 0u);
    EXPECT_TRUE(health.streaming);
    // The stream runs at 100 Hz of the host's clock; on a busy machine the simulated Uno's
    // second takes longer than the wall's, so the count is against the wall time it took.
    const double sent = static_cast<double>(health.setpointsSent - sentBefore);
    EXPECT_NEAR(sent, 100.0 * wallS, 30.0 * wallS) << "in " << wallS << " s of wall time";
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
    WritingLoop loop(plate, {1300, 1300, 1300});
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

namespace ballplate::hil {
namespace {

// Safety rule 4: after a firmware restart nothing old goes out. The loop keeps writing its
// tilted setpoint, but from the boot banner on the rig sends nothing, so the board stays at the
// neutral it booted to, until the operator clears.
TEST(SerialRig, AfterAFirmwareRestartNothingIsSentUntilCleared) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    rig::SerialRig plate(uno.portPath(), quickOptions());
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    WritingLoop loop(plate, {1300, 1300, 1300});
    ASSERT_TRUE(
        waitOnUno(uno, 2.0, [&] { return std::abs(uno.pca().pulseUs(0) - 1300.0) < kTickUs; }));
    uno.reset();
    ASSERT_TRUE(waitOnUno(uno, 3.0, [&] { return plate.health().resets == 1; }));
    // The PCA9685 kept its outputs through the MCU's reset; the firmware eases them to neutral.
    ASSERT_TRUE(
        waitOnUno(uno, 2.0, [&] { return std::abs(uno.pca().pulseUs(0) - 1086.0) < kTickUs; }))
        << "servo 1 at " << uno.pca().pulseUs(0);
    const double until = uno.timeS() + 0.6;
    double furthestUs = 0.0;
    while (uno.timeS() < until) {
        furthestUs = std::max(furthestUs, std::abs(uno.pca().pulseUs(0) - 1086.0));
        std::this_thread::sleep_for(5ms);
    }
    EXPECT_LT(furthestUs, 2 * kTickUs) << "the old setpoint went out after the restart";
    EXPECT_FALSE(plate.health().streaming);
    EXPECT_NE(plate.health().lastError.find("restarted"), std::string::npos)
        << plate.health().lastError;
    plate.clearAlarm();
    EXPECT_TRUE(
        waitOnUno(uno, 2.0, [&] { return std::abs(uno.pca().pulseUs(0) - 1300.0) < kTickUs; }));
}

// Safety rule 6: a pulse that is not finite or is outside the servo's range never reaches the
// wire, from the rig or from the link itself; the last good pulse goes stale instead.
TEST(SerialRig, PulsesOutOfRangeOrNotFiniteNeverReachTheWire) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    const auto rig = config::loadRigConfig(std::string(BALLPLATE_SOURCE_DIR) + "/calib/rig.json");
    rig::SerialRigOptions options = rig::SerialRigOptions::forRig(rig);
    options.bootWait = 1000ms;
    options.expectedSettings.reset();
    rig::SerialRig plate(uno.portPath(), options);
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    plate.write({1200, 1200, 1200}, 0.0);
    ASSERT_TRUE(
        waitOnUno(uno, 1.0, [&] { return std::abs(uno.pca().pulseUs(0) - 1200.0) < kTickUs; }));
    const double bad[] = {std::nan(""), INFINITY, 1e300, 2450.5, 549.0, -1200.0};
    for (double us : bad) {
        const auto before = plate.health().refusedByHost;
        plate.write({1200, us, 1200}, 0.0);
        EXPECT_EQ(plate.health().refusedByHost, before + 1) << us;
        EXPECT_NE(plate.health().lastError.find("servo 2 pulse"), std::string::npos)
            << plate.health().lastError;
    }
    // Nothing of those reached servo 2; the stream went stale and the watchdog levels it.
    EXPECT_TRUE(waitOnUno(uno, 2.0, [&] { return plate.health().alarm == 1; }));
    EXPECT_GT(uno.pca().pulseUs(1), 549.0);
    EXPECT_LT(uno.pca().pulseUs(1), 2450.0);
    plate.deactivate();
    link::FirmwareLink direct(uno.portPath(), 1000ms);
    for (double us : {std::nan(""), 1e300, 399.0, 2601.0}) {
        try {
            direct.sendSetpoint({1200, us, 1200});
            ADD_FAILURE() << us << " was sent";
        } catch (const link::LinkError& e) {
            EXPECT_NE(std::string(e.what()).find("refusing"), std::string::npos) << e.what();
        }
    }
}

// A pseudo-terminal playing a firmware that answers its GETs with nonsense: the rest of the
// protocol is right (sealed lines, sequence numbers), so only the reply's value is wrong.
class NonsenseFirmware {
  public:
    explicit NonsenseFirmware(std::string getReply) : getReply_(std::move(getReply)) {
        char name[128];
        if (openpty(&master_, &slave_, name, nullptr, nullptr) != 0)
            throw std::runtime_error("no pty");
        path_ = name;
        thread_ = std::thread([this] { serve(); });
    }
    ~NonsenseFirmware() {
        stop_ = true;
        thread_.join();
        close(master_);
        close(slave_);
    }
    const std::string& path() const { return path_; }
    int getsAnswered() const { return gets_.load(); }

  private:
    void reply(const std::string& body) {
        char line[BP_MAX_LINE + 8];
        const auto n = static_cast<std::uint8_t>(body.copy(line, BP_MAX_LINE));
        const std::string sealed(line, bp_seal_line(line, n));
        (void)!::write(master_, sealed.data(), sealed.size());
    }
    void serve() {
        std::string pending;
        while (!stop_) {
            pollfd fd{master_, POLLIN, 0};
            if (poll(&fd, 1, 10) <= 0)
                continue;
            char buffer[256];
            const ssize_t n = ::read(master_, buffer, sizeof buffer);
            if (n <= 0)
                continue;
            pending.append(buffer, static_cast<std::size_t>(n));
            for (auto end = pending.find('\n'); end != std::string::npos;
                 end = pending.find('\n')) {
                const std::string line = pending.substr(0, end);
                pending.erase(0, end + 1);
                const std::string seq = line.substr(0, line.find(' '));
                if (line.find(" HELLO") != std::string::npos) {
                    reply("ok " + seq + " fw=9.9.9 proto=" + std::to_string(BP_PROTOCOL_VERSION));
                } else if (line.find(" GET ") != std::string::npos) {
                    ++gets_;
                    reply("ok " + seq + " " + getReply_);
                } else {
                    reply("ok " + seq);
                }
            }
        }
    }
    std::string getReply_;
    int master_ = -1, slave_ = -1;
    std::string path_;
    std::atomic<bool> stop_{false};
    std::atomic<int> gets_{0};
    std::thread thread_;
};

// Safety rule 7: a firmware whose GET replies hold no number (or no '=') is refused with the
// reason, and the rig's thread carries on retrying; the process does not die of an exception.
TEST(SerialRig, AFirmwareAnsweringNonsenseIsRefusedNotFatal) {
    for (const std::string answer : {"ch1=abc", "ch1", "ch1=99999999999999999999", "ch2=1"}) {
        NonsenseFirmware firmware(answer);
        const auto rig =
            config::loadRigConfig(std::string(BALLPLATE_SOURCE_DIR) + "/calib/rig.json");
        rig::SerialRigOptions options = rig::SerialRigOptions::forRig(rig);
        options.bootWait = 500ms;
        options.firstBackoff = 50ms;
        rig::SerialRig plate(firmware.path(), options);
        EXPECT_FALSE(plate.activate()) << answer;
        const std::string error = plate.health().lastError;
        EXPECT_NE(error.find("not ch1=<integer>"), std::string::npos) << answer << ": " << error;
        EXPECT_FALSE(plate.health().connected);
        // Still trying (with back-off), not dead: more GETs come.
        const int asked = firmware.getsAnswered();
        for (int i = 0; i < 200 && firmware.getsAnswered() == asked; ++i)
            std::this_thread::sleep_for(10ms);
        EXPECT_GT(firmware.getsAnswered(), asked) << answer;
    }
}

}  // namespace
}  // namespace ballplate::hil

namespace ballplate::hil {
namespace {

// Safety rule 8: the host checks what the safety rests on. A firmware watchdog longer than
// 250 ms refuses the connection with the fix; a PWM frequency or oscillator other than the rig
// file's is listed with the other differences (and the window offers to write them).
TEST(SerialRig, ALongWatchdogIsRefusedAndTheTimingSettingsAreCompared) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    {
        link::FirmwareLink direct(uno.portPath(), 1000ms);
        ASSERT_TRUE(direct.request("PUT wdt 1000").ok);
        ASSERT_TRUE(direct.request("PUT freq 60").ok);
    }
    const auto rig = config::loadRigConfig(std::string(BALLPLATE_SOURCE_DIR) + "/calib/rig.json");
    rig::SerialRigOptions options = rig::SerialRigOptions::forRig(rig);
    options.bootWait = 1000ms;
    {
        rig::SerialRig plate(uno.portPath(), options);
        EXPECT_FALSE(plate.activate());
        EXPECT_NE(plate.health().lastError.find("watchdog is 1000 ms"), std::string::npos)
            << plate.health().lastError;
        EXPECT_NE(plate.health().lastError.find("settings wdt=250"), std::string::npos);
    }
    {
        link::FirmwareLink direct(uno.portPath(), 1000ms);
        ASSERT_TRUE(direct.request("PUT wdt 100").ok);  // shorter is safer: accepted
    }
    rig::SerialRig plate(uno.portPath(), options);
    ASSERT_TRUE(plate.activate()) << plate.health().lastError;
    const auto mismatch = plate.health().settingsMismatch;
    ASSERT_EQ(mismatch.size(), 1u) << (mismatch.empty() ? "" : mismatch[0]);
    EXPECT_EQ(mismatch[0], "freq: firmware 60, rig file 50");
}

}  // namespace
}  // namespace ballplate::hil
