// The safety supervisor's rules on their own: arming, latching, clearing, and the one stop that
// reaches every seat.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "../test_paths.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "ballplate/twin/digital_twin.hpp"
#include "ballplate/twin/twin_rig.hpp"

namespace ballplate::safety {
namespace {

TEST(Arming, ARealRigArmsOnlyAfterAnExplicitLevelThenAMode) {
    ArmingState state(Arming::Level);
    state.disarm("connected");
    EXPECT_EQ(state.follow(true, true), Arming::Disarmed) << "a Balance left on must not arm";
    EXPECT_EQ(state.reason(), "connected");
    EXPECT_EQ(state.follow(false, true), Arming::Level);
    EXPECT_EQ(state.follow(true, true), Arming::Armed);
    EXPECT_EQ(state.follow(false, true), Arming::Level);
}

TEST(Arming, NoMotionWithoutALiveSourceAndNoSilentRearmWhenItReturns) {
    ArmingState state(Arming::Level);
    EXPECT_EQ(state.follow(true, true), Arming::Armed);
    EXPECT_EQ(state.follow(true, false, "not live"), Arming::Disarmed);
    EXPECT_EQ(state.reason(), "not live");
    EXPECT_EQ(state.follow(true, true), Arming::Disarmed) << "the source came back: still level";
    EXPECT_EQ(state.follow(false, true), Arming::Level);
    EXPECT_EQ(state.follow(true, true), Arming::Armed);
}

// The window's mode selector: an explicit choice stands for the Level first and the mode after,
// so one click arms a seat held level since a connect; it never ends a latched stop.
TEST(Arming, AnExplicitChoiceArmsAHeldLevelSeatButNeverALatchedOne) {
    ArmingState state(Arming::Level);
    state.disarm("connected");
    state.choose();
    EXPECT_EQ(state.follow(true, true), Arming::Armed);
    state.disarm("the source changed");
    state.choose();
    EXPECT_EQ(state.follow(true, false, "not live"), Arming::Disarmed)
        << "a choice does not make a recording live";
    EXPECT_EQ(state.reason(), "not live");
    state.latch(Arming::Stopped, "E-stop");
    state.choose();
    EXPECT_EQ(state.follow(true, true), Arming::Stopped);
    EXPECT_EQ(state.reason(), "E-stop");
    state.clear();
    EXPECT_EQ(state.follow(true, true), Arming::Disarmed) << "the clear alone arms nothing";
    state.choose();
    EXPECT_EQ(state.follow(true, true), Arming::Armed);
}

TEST(Arming, ALatchedStopLastsUntilClearedAndTheClearDisarms) {
    ArmingState state(Arming::Level);
    ASSERT_EQ(state.follow(true, true), Arming::Armed);
    state.latch(Arming::Stopped, "E-stop");
    EXPECT_EQ(state.follow(false, true), Arming::Stopped) << "choosing Level does not clear";
    state.disarm("source changed");
    EXPECT_EQ(state.state(), Arming::Stopped);
    EXPECT_EQ(state.reason(), "E-stop") << "a later disarm does not hide the stop's reason";
    state.latch(Arming::Alarm, "watchdog");
    state.latch(Arming::Alarm, "watchdog");
    EXPECT_EQ(state.state(), Arming::Alarm);
    EXPECT_EQ(state.reason(), "E-stop; then watchdog");
    state.clear();
    EXPECT_EQ(state.state(), Arming::Disarmed);
    EXPECT_EQ(state.follow(true, true), Arming::Disarmed);
    EXPECT_EQ(state.follow(false, true), Arming::Level) << "never stuck after a clear";
    EXPECT_EQ(state.follow(true, true), Arming::Armed);
}

TEST(Arming, AFaultRepeatedEveryTickDoesNotGrowWithoutEnd) {
    ArmingState state;
    for (int i = 0; i < 10000; ++i)
        state.latch(Arming::Stopped, "fault " + std::to_string(i));
    EXPECT_LT(state.reason().size(), 1100u);
}

TEST(Supervisor, StopAllReachesEverySeatAndForgetsClosedOnes) {
    Supervisor supervisor;
    auto loop = supervisor.open("control loop");
    auto commissioning = supervisor.open("commissioning");
    {
        auto gone = supervisor.open("flasher");
        EXPECT_EQ(supervisor.seats().size(), 3u);
    }
    EXPECT_EQ(supervisor.seats().size(), 2u);
    const auto rig = config::loadRigConfig(std::string(BALLPLATE_SOURCE_DIR) + "/calib/rig.json");
    twin::DigitalTwin twin(rig, twin::TwinParams{});
    loop->hold(std::make_shared<twin::TwinRig>(twin));
    EXPECT_EQ(loop->arming(), Arming::Level) << "the twin holds no real plate: it may balance";
    const auto outcomes = supervisor.stopAll("E-stop");
    ASSERT_EQ(outcomes.size(), 2u);
    EXPECT_EQ(loop->arming(), Arming::Stopped);
    EXPECT_EQ(commissioning->arming(), Arming::Stopped);
    EXPECT_EQ(commissioning->fault(), "E-stop");
    EXPECT_TRUE(outcomes[0].rigStopped);
    EXPECT_EQ(describeStopFailures(outcomes), "");
}

// A serial rig whose port never opened: its stop cannot go out, which is retried, told, and
// latched with what the plate does instead.
TEST(Supervisor, AStopThatCannotGetOutIsRetriedAndTold) {
    Supervisor supervisor;
    auto seat = supervisor.open("control loop");
    const std::string missing = ballplate::testing::scratchPath("no_such_port");
    rig::SerialRigOptions options;
    options.bootWait = std::chrono::milliseconds(50);
    auto serial = std::make_shared<rig::SerialRig>(missing, options);
    seat->hold(serial);
    EXPECT_EQ(seat->arming(), Arming::Disarmed);
    EXPECT_TRUE(seat->holdsRealRig());
    const auto outcomes = supervisor.stopAll("E-stop");
    ASSERT_EQ(outcomes.size(), 1u);
    EXPECT_FALSE(outcomes[0].rigStopped);
    EXPECT_EQ(outcomes[0].attempts, 3);
    EXPECT_NE(outcomes[0].detail.find("watchdog"), std::string::npos) << outcomes[0].detail;
    EXPECT_NE(describeStopFailures(outcomes).find(missing), std::string::npos);
    EXPECT_NE(seat->fault().find("could not be sent"), std::string::npos) << seat->fault();
}

// A port is one seat's at a time, whatever name it goes by (a /dev/serial/by-id link and the
// device it points to); the refusal names the holder, and the port is free once its seat goes.
TEST(Supervisor, APortIsHeldByOneSeatUnderAnyOfItsNames) {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "ballplate_port_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    const std::filesystem::path dir = pattern;
    const auto device = dir / "ttyACM0";
    std::ofstream(device.string()).put('\n');
    std::filesystem::create_symlink(device, dir / "usb-Arduino_Uno");
    Supervisor& supervisor = Supervisor::global();
    {
        const auto loop = supervisor.openOnPort("control loop", device.string());
        EXPECT_EQ(supervisor.holderOf((dir / "usb-Arduino_Uno").string()), "control loop");
        try {
            supervisor.openOnPort("flasher", (dir / "usb-Arduino_Uno").string());
            ADD_FAILURE() << "a second seat took the port";
        } catch (const PortHeld& e) {
            EXPECT_NE(std::string(e.what()).find("held by the control loop"), std::string::npos)
                << e.what();
        }
        const auto other = supervisor.openOnPort("flasher", (dir / "ttyACM1").string());
        EXPECT_EQ(supervisor.holderOf((dir / "ttyACM1").string()), "flasher");
    }
    EXPECT_EQ(supervisor.holderOf(device.string()), "");
    EXPECT_NO_THROW(supervisor.openOnPort("flasher", device.string()));
    std::filesystem::remove_all(dir);
}

// A seat that claims a port but holds no rig of ours (the flasher, while avrdude has the
// board) cannot stop the plate: the stop says so and what the plate does, and it latches.
TEST(Supervisor, AStopOnASeatThatCannotReachThePlateSaysWhatThePlateDoes) {
    const auto seat = Supervisor::global().openOnPort("flasher", "/dev/ttyBP_FLASH_TEST",
                                                      "in its bootloader: servos hold");
    const auto outcomes = Supervisor::global().stopAll("STOP");
    const auto it = std::find_if(outcomes.begin(), outcomes.end(),
                                 [](const StopOutcome& o) { return o.holder == "flasher"; });
    ASSERT_NE(it, outcomes.end());
    EXPECT_FALSE(it->rigStopped);
    EXPECT_EQ(it->rigName, "/dev/ttyBP_FLASH_TEST");
    EXPECT_NE(describeStopFailures(outcomes).find("/dev/ttyBP_FLASH_TEST (flasher): in its "
                                                  "bootloader: servos hold"),
              std::string::npos)
        << describeStopFailures(outcomes);
    EXPECT_EQ(seat->arming(), Arming::Stopped);
    EXPECT_EQ(seat->fault(), "STOP");
}

}  // namespace
}  // namespace ballplate::safety
