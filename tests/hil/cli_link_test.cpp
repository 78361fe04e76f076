// `ballplate link` and `ballplate ports`, run as an operator would, against the simulated Uno.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../run_ballplate.hpp"
#include "simulated_uno.hpp"

namespace ballplate::hil {
namespace {

using testing::Outcome;
using testing::runBallplate;

class LinkCommand : public ::testing::Test {
  protected:
    SimulatedUno uno{BALLPLATE_FIRMWARE_ELF};
    nlohmann::json run(const std::string& action, int expectedExit = 0) {
        const Outcome o = runBallplate("link --port " + uno.portPath() + " " + action);
        EXPECT_EQ(o.exitCode, expectedExit) << o.out;
        return nlohmann::json::parse(o.out);
    }
};

TEST_F(LinkCommand, SetMovesTheServosAndStatusShowsIt) {
    const auto set = run("set 1500 1400.5 1300");
    EXPECT_TRUE(set["reply"]["ok"].get<bool>());
    EXPECT_EQ(set["protocol"].get<int>(), 1);
    EXPECT_NEAR(uno.pca().pulseUs(1), 1400.5, 2.5);
    const auto status = run("status");
    EXPECT_NE(status["reply"]["payload"].get<std::string>().find("st="), std::string::npos);
}

TEST_F(LinkCommand, SettingsAreListedChangedAndStored) {
    const auto all = run("settings");
    EXPECT_EQ(all["wdt"].get<int>(), 250);
    EXPECT_EQ(all["neu1"].get<int>(), 1086);
    EXPECT_EQ(all.size(), 22u);
    const auto changed = run("settings wdt=500 trim2=-10");
    EXPECT_TRUE(changed["saved"].get<bool>());
    EXPECT_EQ(run("settings")["trim2"].get<int>(), -10);
    uno.powerCycle();
    EXPECT_EQ(run("settings")["wdt"].get<int>(), 500);
}

TEST_F(LinkCommand, RefusedValuesExitNonZeroWithTheFirmwaresError) {
    const auto refused = run("settings wdt=1", 3);
    EXPECT_EQ(refused["reply"]["error"].get<int>(), 7);
    EXPECT_EQ(run("settings")["wdt"].get<int>(), 250);
}

TEST_F(LinkCommand, LevelAndClearAnswer) {
    EXPECT_TRUE(run("level")["reply"]["ok"].get<bool>());
    EXPECT_TRUE(run("clear")["reply"]["ok"].get<bool>());
    EXPECT_TRUE(run("ping")["reply"]["ok"].get<bool>());
}

// `link stop` puts the stop byte on the wire without a handshake: the firmware alarms (2).
TEST_F(LinkCommand, StopSendsTheStopByteWithoutAHandshake) {
    const Outcome o = runBallplate("link --port " + uno.portPath() + " stop");
    EXPECT_EQ(o.exitCode, 0) << o.out;
    const auto status = run("status");  // a session of its own, after the stop arrived
    EXPECT_NE(uno.stopByteCycle(), 0u);
    EXPECT_NE(status["reply"]["payload"].get<std::string>().find("al=2"), std::string::npos)
        << status.dump();
}

// `settings --from-rig` writes what the rig file implies and stores it: a firmware whose
// neutral pulses were changed by hand gets the rig file's back, through a power cycle.
TEST_F(LinkCommand, SettingsFromTheRigFileAreWrittenAndStored) {
    run("settings neu1=1100 ch1=5");
    const auto written =
        run("settings --from-rig --rig " + std::string(BALLPLATE_SOURCE_DIR) + "/calib/rig.json");
    EXPECT_EQ(written["differed"].size(), 2u) << written.dump();
    EXPECT_TRUE(written["still_differ"].empty());
    EXPECT_EQ(written["written"]["neu1"].get<int>(), 1086);
    uno.powerCycle();
    const auto all = run("settings");
    EXPECT_EQ(all["neu1"].get<int>(), 1086);
    EXPECT_EQ(all["ch1"].get<int>(), 0);
}

TEST(PortsCommand, ListsPortsAsJson) {
    const Outcome o = runBallplate("ports");
    ASSERT_EQ(o.exitCode, 0);
    EXPECT_TRUE(nlohmann::json::parse(o.out).is_array());
}

}  // namespace
}  // namespace ballplate::hil
