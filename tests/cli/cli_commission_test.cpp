#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../run_ballplate.hpp"
#include "../test_paths.hpp"
#include "run_json.hpp"

// `commission` on a twin standing in for a rig.
namespace ballplate::testing {
namespace {

TEST(Cli, CommissionFindsATwinsTrimsWritesTheRigFileAndSimRunsTheIdentifiedTwin) {
    const std::string dir = ballplate::testing::scratchPath("commission_cli");
    std::filesystem::create_directories(dir);
    const std::string hidden = dir + "/hidden.json", rig = dir + "/rig.json",
                      identified = dir + "/identified.json";
    std::ofstream(hidden)
        << R"({"schema_version": 1, "twin": {"servo_trim_error_deg": [1.0, -0.5, 0.0],
                                                             "camera_latency_s": 0.08}})";
    std::filesystem::copy_file(sourcePath("calib/rig.json"), rig,
                               std::filesystem::copy_options::overwrite_existing);
    const auto r = runJson("commission --steps level,timing --twin " + hidden + " --rig " + rig +
                           " --write --twin-out " + identified);
    ASSERT_TRUE(r["succeeded"].get<bool>()) << r.dump(2);
    for (const auto& error : r["against_truth"]["trim_error_deg"])
        EXPECT_LT(std::abs(error.get<double>()), 0.15) << r["against_truth"].dump();
    EXPECT_NEAR(r["timing"]["camera_latency_s"].get<double>(), 0.08, 0.01);
    EXPECT_FALSE(r.contains("maps"));  // only the steps asked for
    // The rig file now carries the trims (the old one kept), and the twin file reads back.
    const auto before = nlohmann::json::parse(std::ifstream(rig + ".bak"));
    const auto after = nlohmann::json::parse(std::ifstream(rig));
    EXPECT_NE(after["servos"][0]["horn_level_deg"], before["servos"][0]["horn_level_deg"]);
    const auto sim = runJson("sim --scenario step --rig " + rig + " --twin " + identified);
    EXPECT_FALSE(sim["fell"].get<bool>());
    EXPECT_NEAR(
        nlohmann::json::parse(std::ifstream(identified))["twin"]["camera_latency_s"].get<double>(),
        0.08, 0.01);
}

TEST(Cli, CommissionStopsOnAnUnpluggedServoAndWritesNothing) {
    const std::string dir = ballplate::testing::scratchPath("commission_cli_unplugged");
    std::filesystem::create_directories(dir);
    const std::string hidden = dir + "/hidden.json", rig = dir + "/rig.json";
    std::ofstream(hidden) << R"({"schema_version": 1, "twin": {"servo_channels": [0, 1, 9]}})";
    std::filesystem::copy_file(sourcePath("calib/rig.json"), rig,
                               std::filesystem::copy_options::overwrite_existing);
    const Outcome o = runBallplate("commission --steps servos,level --twin " + hidden + " --rig " +
                                   rig + " --write --twin-out " + dir + "/twin.json");
    EXPECT_EQ(o.exitCode, 3) << o.out;
    EXPECT_NE(o.out.find("channel 2 moves no servo"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("no file written"), std::string::npos) << o.out;
    EXPECT_FALSE(std::filesystem::exists(rig + ".bak"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/twin.json"));
    // The window refuses a twin file it cannot use before opening.
    const Outcome gui =
        runBallplate("gui --twin " + hidden + ".missing", "QT_QPA_PLATFORM=offscreen");
    EXPECT_NE(gui.exitCode, 0);
    EXPECT_NE(gui.out.find(hidden + ".missing"), std::string::npos) << gui.out;
    const Outcome usage = runBallplate("commission --steps level,wobble");
    EXPECT_NE(usage.exitCode, 0);
    EXPECT_NE(usage.out.find("unknown step 'wobble'"), std::string::npos) << usage.out;
}

}  // namespace
}  // namespace ballplate::testing
