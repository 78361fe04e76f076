// Hardware-in-the-loop: the real firmware ELF on simavr, driven by the host link over a pty.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <random>
#include <set>
#include <thread>

#include "ballplate/link/firmware_link.hpp"
#include "ballplate/rig/firmware_settings.hpp"
#include "bp_protocol.h"
#include "bp_settings_table.h"
#include "simulated_uno.hpp"

namespace ballplate::hil {
namespace {

using namespace std::chrono_literals;
constexpr double kTickUs = 1e6 * 122 / 25e6;  // prescale 121 at 50 Hz: 4.88 µs
const std::array<double, 3> kNeutralUs{1086, 953, 975};

class Firmware : public ::testing::Test {
  protected:
    SimulatedUno uno{BALLPLATE_FIRMWARE_ELF};
    std::unique_ptr<link::FirmwareLink> host = std::make_unique<link::FirmwareLink>(uno.portPath());

    double outputUs(int channel) { return uno.pca().pulseUs(channel); }
    // Whatever a test did, the firmware must never have crashed the simulated CPU.
    void TearDown() override { EXPECT_FALSE(uno.crashed()); }
    std::size_t changeCount() { return uno.pca().changes().size(); }
};

TEST_F(Firmware, BootsWithItsBannerAndTheServosAtNeutral) {
    EXPECT_EQ(host->banner().firmwareVersion, BP_FIRMWARE_VERSION);
    EXPECT_EQ(host->banner().protocolVersion, BP_PROTOCOL_VERSION);
    EXPECT_TRUE(host->settingsWereRestored());  // a blank EEPROM holds no valid block
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(outputUs(ch), kNeutralUs[ch], kTickUs / 2);
    EXPECT_EQ(uno.pca().prescale(), 121);
    EXPECT_TRUE(host->request("PING").ok);
}

TEST_F(Firmware, PulsesArriveWithinOneTickOfTheCommand) {
    std::mt19937 random(1);
    std::uniform_real_distribution<double> pulse(560.0, 2440.0);
    for (int k = 0; k < 25; ++k) {
        const std::array<double, 3> wanted{std::round(pulse(random) * 100) / 100,
                                           std::round(pulse(random) * 100) / 100,
                                           std::round(pulse(random) * 100) / 100};
        const link::Reply reply = host->setPulses(wanted);
        ASSERT_TRUE(reply.ok) << reply.errorCode;
        for (int ch = 0; ch < 3; ++ch) {
            EXPECT_NEAR(outputUs(ch), wanted[ch], kTickUs / 2 + 1e-9) << "command " << k;
        }
    }
}

// DEFAULTS sets the PWM frequency again, which puts the PCA9685 to sleep; the chip's outputs
// stay off after it wakes until they are written again (the model follows the datasheet).
TEST_F(Firmware, DefaultsLeavesAllThreeOutputsDriven) {
    ASSERT_TRUE(host->setPulses({1200, 1300, 1400}).ok);
    ASSERT_TRUE(host->request("DEFAULTS").ok);
    EXPECT_NEAR(outputUs(0), 1200.0, kTickUs / 2);
    EXPECT_NEAR(outputUs(1), 1300.0, kTickUs / 2);
    EXPECT_NEAR(outputUs(2), 1400.0, kTickUs / 2);
    ASSERT_TRUE(host->request("LEVEL").ok);
    std::this_thread::sleep_for(600ms);  // easing at about 1000 µs/s
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(outputUs(ch), kNeutralUs[ch], kTickUs / 2) << "channel " << ch;
}

// The model itself: a frequency change (PUT freq) sleeps the chip and the firmware rewrites
// the outputs, as DEFAULTS must.
TEST_F(Firmware, FrequencyChangeKeepsTheOutputsDriven) {
    ASSERT_TRUE(host->setPulses({1200, 1300, 1400}).ok);
    ASSERT_TRUE(host->request("PUT freq 60").ok);
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_GT(outputUs(ch), 1000.0) << "channel " << ch;
}

TEST_F(Firmware, AllThreeChannelsChangeInOneI2cTransaction) {
    const std::size_t before = changeCount();
    for (int k = 0; k < 10; ++k) {
        ASSERT_TRUE(host->setPulses({1200.0 + 20 * k, 1300.0 + 20 * k, 1400.0 + 20 * k}).ok);
    }
    const auto changes = uno.pca().changes();
    ASSERT_EQ(changes.size(), before + 10);
    for (std::size_t i = before; i < changes.size(); ++i) {
        EXPECT_EQ(changes[i].channels, (std::vector<int>{0, 1, 2})) << i;
    }
}

TEST_F(Firmware, StreamedSetpointsAreMatchedToTheirRepliesWithoutWaiting) {
    const std::size_t before = changeCount();
    for (int k = 0; k < 50; ++k) {
        host->sendSetpoint({1200.0 + 10 * k, 1300.0, 1400.0 - 10 * k});
        host->collectReplies(20ms);  // a 50 Hz sender
    }
    host->collectReplies(100ms);
    EXPECT_EQ(host->health().streamed, 50u);
    EXPECT_EQ(host->health().streamedOk, 50u);
    EXPECT_EQ(host->health().misses, 0u);
    EXPECT_EQ(host->outstanding(), 0u);
    EXPECT_EQ(changeCount() - before, 50u);
    EXPECT_NEAR(outputUs(2), 1400.0 - 490.0, kTickUs / 2);
}

TEST_F(Firmware, StreamedSetpointsWithoutRepliesCountAsMisses) {
    uno.setHostToUnoConnected(false);
    for (int k = 0; k < 3; ++k)
        host->sendSetpoint({1500, 1500, 1500});
    host->collectReplies(400ms, 200ms);
    EXPECT_EQ(host->health().misses, 3u);
    EXPECT_EQ(host->outstanding(), 0u);
    uno.setHostToUnoConnected(true);
    EXPECT_TRUE(host->request("PING").ok);  // the link recovers when the wire does
}

TEST_F(Firmware, OutOfRangePulsesAreClampedToTheServoRange) {
    const link::Reply reply = host->setPulses({500.0, 1500.0, 2500.0});
    ASSERT_TRUE(reply.ok);
    EXPECT_EQ(reply.payload, "clamped=5");  // servos 1 and 3
    EXPECT_NEAR(outputUs(0), 550.0, kTickUs / 2);
    EXPECT_NEAR(outputUs(2), 2450.0, kTickUs / 2);
}

TEST_F(Firmware, WatchdogFiresOnTimeAndEasesThePlateToNeutral) {
    ASSERT_TRUE(host->setPulses({1500, 1500, 1500}).ok);
    const std::uint64_t commandCycle = uno.pca().changes().back().cycle;
    const std::size_t after = changeCount();
    host->pollPushes(400ms);
    EXPECT_EQ(host->lastAlarm(), BP_ALARM_WATCHDOG);
    const auto changes = uno.pca().changes();
    ASSERT_GT(changes.size(), after);
    const double firedMs = (changes[after].cycle - commandCycle) / 16e3;
    EXPECT_NEAR(firedMs, 250.0, 20.0);  // default watchdog 250 ms, ±20 ms
    host->pollPushes(1000ms);
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(outputUs(ch), kNeutralUs[ch], kTickUs / 2);
}

TEST_F(Firmware, AlarmRefusesMotionUntilCleared) {
    host->sendStop();
    host->pollPushes(100ms);
    EXPECT_EQ(host->lastAlarm(), BP_ALARM_STOP);
    const link::Reply refused = host->setPulses({1500, 1500, 1500});
    EXPECT_TRUE(refused.answered);
    EXPECT_EQ(refused.errorCode, BP_ERR_ALARM);
    EXPECT_NE(outputUs(0), 1500.0);
    ASSERT_TRUE(host->request("CLEAR").ok);
    EXPECT_TRUE(host->setPulses({1500, 1500, 1500}).ok);
    EXPECT_NEAR(outputUs(0), 1500.0, kTickUs / 2);
}

TEST_F(Firmware, ReplayedAndStaleLinesAreRefused) {
    int raw = open(uno.portPath().c_str(), O_RDWR | O_NOCTTY);
    ASSERT_GE(raw, 0);
    ASSERT_TRUE(host->request("PING").ok);  // sequence 2 on the wire
    char line[BP_MAX_REPLY];
    const std::string stale = "1 SET 2000 2000 2000";
    stale.copy(line, stale.size());
    const auto n = bp_seal_line(line, static_cast<std::uint8_t>(stale.size()));
    ASSERT_EQ(write(raw, line, n), n);
    host->pollPushes(100ms);
    close(raw);
    EXPECT_NE(outputUs(0), 2000.0);
}

// At least 10,000 lines of noise, corrupted commands and valid ones: every pulse the PCA9685
// ever outputs is one that a valid command asked for (or the neutral it booted with).
TEST_F(Firmware, CorruptedLinesAndRandomBytesNeverProduceAnUncommandedPulse) {
    // Watchdog timing has its own test; here a scheduling hiccup of the test machine must not
    // turn into an alarm that refuses the rest of the commands.
    ASSERT_TRUE(host->request("PUT wdt 2000").ok);
    int raw = open(uno.portPath().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    ASSERT_GE(raw, 0);
    std::mt19937 random(7);
    std::uniform_int_distribution<int> anyByte(0, 255);
    std::uniform_int_distribution<int> length(1, 12);
    std::uniform_int_distribution<int> pulse(600, 2400);
    std::set<int> allowedTicks;
    for (double us : kNeutralUs)
        allowedTicks.insert(static_cast<int>(std::lround(us / kTickUs)));
    auto sealedSet = [&](int seq, const std::array<int, 3>& us) {
        char line[BP_MAX_REPLY];
        const std::string body = std::to_string(seq) + " SET " + std::to_string(us[0]) + " " +
                                 std::to_string(us[1]) + " " + std::to_string(us[2]);
        body.copy(line, body.size());
        return std::string(line, bp_seal_line(line, static_cast<std::uint8_t>(body.size())));
    };
    int lines = 0;
    int seq = 1000;
    int valid = 0;
    for (int round = 0; round < 420; ++round) {
        std::string burst;
        for (int k = 0; k < 24; ++k, ++lines) {
            if (k % 2 == 0) {  // a command with one to three bits flipped
                std::string bad = sealedSet(++seq, {pulse(random), pulse(random), pulse(random)});
                for (int f = 1 + k % 3; f > 0; --f) {
                    bad[random() % (bad.size() - 1)] ^= static_cast<char>(1 << (random() % 8));
                }
                for (char& ch : bad) {
                    if (ch == static_cast<char>(BP_STOP_BYTE))
                        ch = 'x';
                }
                burst += bad + "\n";
            } else {  // pure noise, never the stop byte
                for (int b = length(random); b > 0; --b) {
                    const int byte = anyByte(random);
                    burst += static_cast<char>(byte == BP_STOP_BYTE ? 'x' : byte);
                }
                burst += "\n";
            }
        }
        // Then a valid command: it keeps the watchdog fed and gives a known pulse.
        const std::array<int, 3> us{pulse(random), pulse(random), pulse(random)};
        for (int v : us)
            allowedTicks.insert(static_cast<int>(std::lround(v / kTickUs)));
        burst += sealedSet(++seq, us);
        ++lines;
        ++valid;
        std::size_t sent = 0;
        while (sent < burst.size()) {
            const ssize_t n = write(raw, burst.data() + sent, burst.size() - sent);
            if (n > 0)
                sent += static_cast<std::size_t>(n);
            char sink[512];
            while (read(raw, sink, sizeof sink) > 0) {
            }
        }
        // Let the burst drain at 115200 baud (11.5 bytes per ms) before the next one.
        host->pollPushes(std::chrono::milliseconds(5 + burst.size() * 12 / 100));
    }
    host->pollPushes(50ms);  // less than the watchdog: every output so far was commanded
    const std::uint64_t alarms = host->health().alarms;
    close(raw);
    EXPECT_GE(lines, 10000);
    const auto changes = uno.pca().changes();
    std::printf("lines %d, valid %d, output changes %zu\n", lines, valid, changes.size());
    EXPECT_EQ(alarms, 0u);  // the valid commands kept the watchdog fed throughout
    EXPECT_GE(changes.size(), static_cast<std::size_t>(valid * 9 / 10));  // they got through
    for (const auto& change : changes) {
        for (int ch = 0; ch < 3; ++ch) {
            ASSERT_TRUE(allowedTicks.count(change.ticks[ch])) << "uncommanded " << change.ticks[ch];
        }
    }
}

// A restarted host numbers from 1 again: HELLO starts its session, so the firmware does not
// refuse its commands as stale until the count passes the first session's.
TEST_F(Firmware, ANewHostSessionIsAcceptedWithoutAReset) {
    for (int k = 0; k < 30; ++k)
        ASSERT_TRUE(host->request("PING").ok);
    host.reset();
    host = std::make_unique<link::FirmwareLink>(uno.portPath(), 1000ms);
    EXPECT_EQ(host->banner().firmwareVersion, BP_FIRMWARE_VERSION);  // from HELLO: no banner came
    EXPECT_TRUE(host->setPulses({1300, 1300, 1300}).ok);
}

TEST_F(Firmware, AResetMidRunIsSeenAndTheLinkCarriesOn) {
    ASSERT_TRUE(host->setPulses({1500, 1500, 1500}).ok);
    uno.reset();
    host->pollPushes(300ms);
    EXPECT_EQ(host->health().resets, 1u);
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(outputUs(ch), kNeutralUs[ch], kTickUs / 2);
    EXPECT_TRUE(host->setPulses({1400, 1400, 1400}).ok);  // the host's numbering goes on
    EXPECT_NEAR(outputUs(1), 1400.0, kTickUs / 2);
}

// A reset that cuts a reply short: the host holds part of a line when the boot banner comes, and
// must still see the restart (the firmware ends the cut line first; the host also finds a push
// run into a partial line).
TEST_F(Firmware, AResetInTheMiddleOfAReplyIsStillSeen) {
    ASSERT_TRUE(host->setPulses({1500, 1500, 1500}).ok);
    uno.resetMidLine();
    const link::Reply cut = host->request("STATUS", 100ms);  // its reply is the one cut
    EXPECT_FALSE(cut.answered);
    EXPECT_TRUE(waitOnUno(uno, 1.0,
                          [&] {
                              host->pollPushes(10ms);
                              return host->health().resets == 1;
                          }))
        << "bad lines " << host->health().badLines;
    EXPECT_TRUE(host->setPulses({1400, 1400, 1400}).ok);
}

TEST_F(Firmware, SettingsSurviveAPowerCycle) {
    ASSERT_TRUE(host->request("PUT wdt 400").ok);
    ASSERT_TRUE(host->request("PUT neu2 1000").ok);
    ASSERT_TRUE(host->request("SAVE").ok);
    host.reset();
    uno.powerCycle();
    host = std::make_unique<link::FirmwareLink>(uno.portPath());
    EXPECT_FALSE(host->settingsWereRestored());
    EXPECT_EQ(host->request("GET wdt").payload, "wdt=400");
    EXPECT_NEAR(outputUs(1), 1000.0, kTickUs / 2);  // booted at the stored neutral
}

TEST_F(Firmware, ACorruptedEepromBlockRestoresTheDefaults) {
    ASSERT_TRUE(host->request("PUT wdt 400").ok);
    ASSERT_TRUE(host->request("SAVE").ok);
    std::vector<std::uint8_t> eeprom = uno.eeprom();
    uno.writeEeprom(16 + 12, {static_cast<std::uint8_t>(eeprom[16 + 12] ^ 0x55)});
    host.reset();
    uno.powerCycle();
    host = std::make_unique<link::FirmwareLink>(uno.portPath());
    EXPECT_TRUE(host->settingsWereRestored());
    EXPECT_EQ(host->request("GET wdt").payload, "wdt=250");
}

// Each value is checked against its own range (the firmware's table), one past either end is
// refused and changes nothing, and the ends themselves are taken where no other rule forbids.
TEST_F(Firmware, EverySettingRefusesOnePastItsRangeAndKeepsItsValue) {
    int checked = 0;
    for (const bp_setting_key& key : BP_SETTING_KEYS) {
        for (int servo = 1; servo <= (key.perServo ? 3 : 1); ++servo) {
            const std::string name = key.perServo ? key.name + std::to_string(servo) : key.name;
            const std::string before = host->request("GET " + name).payload;
            for (const long value :
                 {static_cast<long>(key.min) - 1, static_cast<long>(key.max) + 1}) {
                EXPECT_EQ(host->request("PUT " + name + " " + std::to_string(value)).errorCode,
                          BP_ERR_OUT_OF_RANGE)
                    << name << " = " << value;
                EXPECT_EQ(host->request("GET " + name).payload, before) << name;
            }
            ++checked;
        }
    }
    EXPECT_EQ(checked, static_cast<int>(rig::firmwareSettingKeys().size()));
    for (const char* edge : {"trim1 -300", "trim3 300", "wdt 20", "wdt 5000", "osc 23000000",
                             "osc 27000000", "boot 1", "boot 0", "dir2 -1"})
        EXPECT_TRUE(host->request(std::string("PUT ") + edge).ok) << edge;
    EXPECT_EQ(host->request("PUT dir2 0").errorCode, BP_ERR_OUT_OF_RANGE);
    EXPECT_EQ(host->request("GET trim3").payload, "trim3=300");
}

TEST_F(Firmware, AnOldSettingsBlockIsReplacedByTheDefaultsAndSaysWhy) {
    ASSERT_TRUE(host->request("PUT wdt 400").ok);
    ASSERT_TRUE(host->request("SAVE").ok);
    uno.writeEeprom(16, {0});  // the version byte of a block from another firmware
    host.reset();
    uno.powerCycle();
    host = std::make_unique<link::FirmwareLink>(uno.portPath());
    EXPECT_EQ(host->settingsRestoredReason(), "version");
    EXPECT_EQ(host->request("GET wdt").payload, "wdt=250");
}

TEST_F(Firmware, BootUnpoweredLeavesTheServosLimpUntilTheFirstCommand) {
    ASSERT_TRUE(host->request("PUT boot 1").ok);
    ASSERT_TRUE(host->request("SAVE").ok);
    host.reset();
    uno.powerCycle();
    host = std::make_unique<link::FirmwareLink>(uno.portPath());
    for (int ch = 0; ch < 3; ++ch)
        EXPECT_EQ(uno.pca().pulseUs(ch), 0.0) << ch;
    ASSERT_TRUE(host->setPulses({1500, 1500, 1500}).ok);
    EXPECT_NEAR(outputUs(0), 1500.0, kTickUs / 2);
}

TEST_F(Firmware, AnI2cFailureIsReportedAndRaisesAnAlarm) {
    uno.pca().setResponding(false);  // the PCA9685 board unplugged or unpowered
    const link::Reply reply = host->setPulses({1500, 1500, 1500});
    EXPECT_TRUE(reply.answered);
    EXPECT_EQ(reply.errorCode, BP_ERR_I2C);
    host->pollPushes(20ms);
    EXPECT_EQ(host->lastAlarm(), BP_ALARM_I2C);
    EXPECT_TRUE(host->request("STATUS").ok);  // the firmware itself keeps answering
    uno.pca().setResponding(true);
    EXPECT_EQ(host->setPulses({1500, 1500, 1500}).errorCode, BP_ERR_ALARM);
    ASSERT_TRUE(host->request("CLEAR").ok);
    EXPECT_TRUE(host->setPulses({1500, 1500, 1500}).ok);
    EXPECT_NEAR(outputUs(0), 1500.0, kTickUs / 2);
}

TEST_F(Firmware, SettingsAreValidated) {
    EXPECT_EQ(host->request("PUT wdt 5").errorCode, BP_ERR_OUT_OF_RANGE);
    EXPECT_EQ(host->request("PUT ch2 0").errorCode, BP_ERR_OUT_OF_RANGE);      // taken by servo 1
    EXPECT_EQ(host->request("PUT min1 1200").errorCode, BP_ERR_OUT_OF_RANGE);  // above neutral
    EXPECT_EQ(host->request("PUT speed 3").errorCode, BP_ERR_UNKNOWN_KEY);
    EXPECT_EQ(host->request("GET wdt").payload, "wdt=250");
}

}  // namespace
}  // namespace ballplate::hil
