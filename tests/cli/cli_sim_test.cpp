#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "../run_ballplate.hpp"
#include "../test_paths.hpp"
#include "ballplate/common/median.hpp"
#include "run_json.hpp"

// `sim`, `tune`, `live` and the headless demo on the twin.
namespace {

using ballplate::testing::Outcome;
using ballplate::testing::runBallplate;
using ballplate::testing::runJson;

TEST(Cli, SimPrintsTheMetricsAndWritesTheCsv) {
    const std::string csv = ballplate::testing::scratchPath("step.csv");
    const auto m = runJson("sim --scenario step --csv " + csv);
    EXPECT_LE(m["settling_s"].get<double>(), 1.5);
    EXPECT_LE(m["overshoot_pct"].get<double>(), 10.0);
    EXPECT_LT(m["rms_mm"].get<double>(), 1.0);
    EXPECT_FALSE(m["fell"].get<bool>());
    EXPECT_GT(m["max_tilt_deg"].get<double>(), 1.0);
    std::ifstream in(csv);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header.rfind("time_s,ball_x_m,ball_y_m,setpoint_x_m", 0), 0u) << header;
    int rows = 0;
    for (std::string line; std::getline(in, line);)
        ++rows;
    EXPECT_GE(rows, 800);  // 8 s at 100 Hz
}

TEST(Cli, SimTakesGainsInOperatorUnits) {
    const auto m = runJson("sim --scenario step --gains 0.32 0.09 0.40");
    EXPECT_NEAR(m["gains"]["kp_deg_per_cm"].get<double>(), 0.32, 1e-12);
    EXPECT_NEAR(m["gains"]["ki_deg_per_cm_s"].get<double>(), 0.09, 1e-12);
    EXPECT_NEAR(m["gains"]["kd_deg_s_per_cm"].get<double>(), 0.40, 1e-12);
}

// Tuned gains travel whole: `tune --out` writes a gains file, and `sim --gains-file` on the
// same twin and the same seeds (7-18) gives exactly the figures tune printed, for the planned
// step and the plain one (tune reports each step by its worst seed).
TEST(Cli, TuneWritesAGainsFileThatSimReproducesOnTheSameSeeds) {
    const std::string dir = ballplate::testing::scratchPath("");
    const std::string file = dir + "fast_camera_twin.json";
    const std::string gainsFile = dir + "fast_camera_gains.json";
    std::ofstream(file) << R"({"schema_version": 1, "twin": {"camera_fps": 60,
                                                          "camera_latency_s": 0.02}})";
    const auto t =
        runJson("tune --settle 1.0 --overshoot 5 --twin " + file + " --out " + gainsFile);
    ASSERT_TRUE(t["met"].get<bool>());
    EXPECT_LE(t["measured"]["step_settling_s"].get<double>(), 1.0 * 1.2);
    EXPECT_LE(t["measured"]["step_overshoot_pct"].get<double>(), 8.0);
    const std::string plainStep = dir + "plain_step.json";
    std::ofstream(plainStep) << R"({"schema_version": 2, "name": "plain", "duration_s": 8,
        "moves": "step", "ball": {"x_m": 0.10, "y_m": 0.0},
        "setpoints": [{"t_s": 0, "x_m": 0.0, "y_m": 0.0}]})";
    std::vector<double> planned, plannedOvershoot, plain;
    for (int seed = 7; seed <= 18; ++seed) {
        const std::string common =
            " --twin " + file + " --gains-file " + gainsFile + " --seed " + std::to_string(seed);
        const auto step = runJson("sim --scenario step" + common);
        planned.push_back(step["settling_s"].get<double>());
        plannedOvershoot.push_back(step["overshoot_pct"].get<double>());
        plain.push_back(
            runJson("sim --scenario " + plainStep + common)["settling_s"].get<double>());
    }
    const auto& m = t["measured"];
    EXPECT_NEAR(*std::max_element(planned.begin(), planned.end()),
                m["step_settling_s"].get<double>(), 1e-9);
    EXPECT_NEAR(*std::max_element(plain.begin(), plain.end()),
                m["plain_step_settling_s"].get<double>(), 1e-9);
    // The median seed's figures, which decide whether the gains in use set a bar.
    EXPECT_NEAR(ballplate::median(planned), m["typical_step_settling_s"].get<double>(), 1e-9);
    EXPECT_NEAR(ballplate::median(plannedOvershoot), m["typical_step_overshoot_pct"].get<double>(),
                1e-9);
    EXPECT_NEAR(ballplate::median(plain), m["typical_plain_step_settling_s"].get<double>(), 1e-9);
    // The file holds what the two-number --gains cannot: the estimator's tuned values.
    const auto written = nlohmann::json::parse(std::ifstream(gainsFile));
    EXPECT_NEAR(written["gains"]["estimator"]["actuation_delay_s"].get<double>(),
                t["gains"]["actuation_delay_s"].get<double>(), 1e-12);
    EXPECT_NEAR(written["gains"]["estimator"]["acceleration_noise_mps2"].get<double>(),
                t["gains"]["acceleration_noise_mps2"].get<double>(), 1e-12);
    EXPECT_NEAR(written["gains"]["x"]["kp_deg_per_cm"].get<double>(),
                t["gains"]["kp_deg_per_cm"].get<double>(), 1e-12);

    const Outcome both =
        runBallplate("sim --scenario step --gains 1 0 1 --gains-file " + gainsFile);
    EXPECT_EQ(both.exitCode, 64) << both.out;  // a usage error
    const Outcome missingGains = runBallplate("sim --scenario step --gains-file /nowhere/g.json");
    EXPECT_NE(missingGains.exitCode, 0);
    EXPECT_NE(missingGains.out.find("/nowhere/g.json"), std::string::npos) << missingGains.out;
    EXPECT_TRUE(t["rig_file_misfits"].empty()) << t["rig_file_misfits"];
    // A twin with more play than the shipped rig file knows of: tune says so.
    const std::string loose = dir + "loose_twin.json";
    std::ofstream(loose) << R"({"schema_version": 1, "twin": {"servo_backlash_deg": 1.9}})";
    const Outcome refused =
        runBallplate("tune --settle 0.3 --twin " + loose + " --out " + dir + "never.json");
    EXPECT_EQ(refused.exitCode, 3) << refused.out;
    EXPECT_NE(refused.out.find("servo 2's play is 0.50 deg in the rig file, 1.90 deg on the twin"),
              std::string::npos)
        << refused.out;
    EXPECT_NE(refused.out.find("`ballplate commission --write` writes the rig's own"),
              std::string::npos)
        << refused.out;
    EXPECT_NE(refused.out.find("cannot settle a 10 cm step in 0.3 s"), std::string::npos)
        << refused.out;
    EXPECT_NE(refused.out.find("nothing written"), std::string::npos) << refused.out;
    EXPECT_FALSE(std::ifstream(dir + "never.json").good());
    const Outcome missing = runBallplate("tune --twin /nowhere/twin.json");
    EXPECT_NE(missing.exitCode, 0);
    EXPECT_NE(missing.out.find("/nowhere/twin.json"), std::string::npos) << missing.out;
}

TEST(Cli, SimReportsEachTargetOfASequence) {
    const std::string file = ballplate::testing::scratchPath("sequence.json");
    std::ofstream(file) << R"({"schema_version": 2, "name": "sequence", "duration_s": 9,
        "sequence": [{"x_m": 0.06, "y_m": 0.0, "dwell_s": 1.5, "timeout_s": 4},
                     {"x_m": -0.06, "y_m": 0.04, "dwell_s": 1.5, "timeout_s": 4},
                     {"path": {"kind": "circle", "radius_m": 0.04, "period_s": 3},
                      "laps": 1}]})";
    const auto m = runJson("sim --scenario " + file);
    const auto& sequence = m["sequence"];
    ASSERT_EQ(sequence["targets"].size(), 3u);
    EXPECT_TRUE(sequence["succeeded"].get<bool>());
    EXPECT_EQ(sequence["targets_reached"].get<int>(), 3);
    for (int i = 0; i < 2; ++i) {
        const auto& t = sequence["targets"][i];
        EXPECT_LT(t["entry_s"].get<double>(), 1.2) << i;
        EXPECT_NEAR(t["dwell_s"].get<double>(), 1.5, 0.04) << i;
        EXPECT_NEAR(t["total_s"].get<double>(),
                    t["entry_s"].get<double>() + t["dwell_s"].get<double>(), 1e-9);
    }
    EXPECT_NEAR(sequence["targets"][2]["total_s"].get<double>(), 3.0, 0.04);  // one lap
    EXPECT_TRUE(runJson("sim --scenario step")["sequence"].is_null());
}

// Without a display (whatever the machine running the tests has), no command is the headless
// demo: the scenarios, then the live pipeline through rendered frames holding the ball.
TEST(Cli, NoCommandRunsTheTwinHeadless) {
    const Outcome o = runBallplate("", "env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM");
    EXPECT_EQ(o.exitCode, 0) << o.out;
    for (const char* name : {"step", "push", "circle", "figure8"}) {
        EXPECT_NE(o.out.find(name), std::string::npos) << name;
    }
    std::smatch held;
    ASSERT_TRUE(std::regex_search(o.out, held, std::regex("held within ([0-9.]+) mm RMS")))
        << o.out;
    EXPECT_LT(std::stod(held[1]), 1.5);
    EXPECT_EQ(o.out.find("the ball fell"), std::string::npos);
}

TEST(Cli, LiveRunsTheWindowsPipelineHeadless) {
    const nlohmann::json j = runJson("live --seconds 6 --speed 0");
    EXPECT_EQ(j["fell"], false);
    EXPECT_LT(j["rms_mm"].get<double>(), 1.5);
    EXPECT_NEAR(j["twin_s"].get<double>(), 6.0, 0.1);
    EXPECT_NEAR(j["ticks"].get<double>(), 180.0, 20.0);  // 30 fps camera, whatever the speed
    EXPECT_GT(j["stage_ms"]["plate"].get<double>(), 0.0);
}

}  // namespace
