#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "../test_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/scenario.hpp"

namespace ballplate::twin {
namespace {

nlohmann::json minimal() {
    return {{"schema_version", 1}, {"duration_s", 2.0}};
}

std::string rejection(const nlohmann::json& json) {
    try {
        parseScenario(json, "test.json");
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "";
}

TEST(Scenario, EveryBuiltInParses) {
    const auto names = builtinScenarioNames();
    for (const char* expected :
         {"step", "held-step", "push", "circle", "fast-circle", "figure8", "hold", "sequence"}) {
        EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
    }
    for (const auto& name : names)
        EXPECT_NO_THROW(builtinScenario(name)) << name;
    const Scenario step = builtinScenario("step");
    EXPECT_DOUBLE_EQ(step.initialBall.xM, 0.10);  // a 10 cm step from rest to the centre
    EXPECT_DOUBLE_EQ(step.setpointAt(1.0).xM, 0.0);
    const Scenario held = builtinScenario("held-step");  // held 10 cm out, then to the centre
    EXPECT_DOUBLE_EQ(held.setpointAt(2.9).xM, 0.10);
    EXPECT_DOUBLE_EQ(held.setpointAt(3.0).xM, 0.0);
    EXPECT_DOUBLE_EQ(held.lastEventS(), 3.0);
}

TEST(Scenario, UnknownNameListsTheBuiltIns) {
    try {
        resolveScenario("no-such-scenario");
        FAIL();
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("circle"), std::string::npos) << e.what();
    }
}

TEST(Scenario, SetpointScheduleAndTrajectoryAreFollowedInTime) {
    auto json = minimal();
    json["setpoints"] = {{{"t_s", 0.5}, {"x_m", 0.02}, {"y_m", 0.01}}};
    json["trajectory"] = {
        {"kind", "circle"}, {"radius_m", 0.05}, {"period_s", 4}, {"start_s", 1.0}};
    const Scenario s = parseScenario(json, "test.json");
    EXPECT_DOUBLE_EQ(s.setpointAt(0.2).xM, 0.0);  // an implicit hold at the centre first
    EXPECT_DOUBLE_EQ(s.setpointAt(0.7).xM, 0.02);
    EXPECT_NEAR(s.setpointAt(1.0).xM, 0.05, 1e-12);  // the circle starts at (r, 0)
    EXPECT_NEAR(s.setpointAt(2.0).yM, 0.05, 1e-12);  // a quarter lap later
}

TEST(Scenario, TwinOverridesApply) {
    auto json = minimal();
    json["twin"] = {{"camera_fps", 60},
                    {"servo_backlash_deg", 1.0},
                    {"camera_image_noise_levels", 4.0},
                    {"servo_trim_error_deg", {0.5, 0.0, -0.5}}};
    const Scenario s = parseScenario(json, "test.json");
    EXPECT_DOUBLE_EQ(s.twin.cameraFps, 60.0);
    EXPECT_DOUBLE_EQ(s.twin.servoBacklashDeg, 1.0);
    EXPECT_DOUBLE_EQ(s.twin.cameraImageNoiseLevels, 4.0);
    EXPECT_DOUBLE_EQ(s.twin.servoTrimErrorDeg[2], -0.5);
    EXPECT_DOUBLE_EQ(s.twin.cameraLatencyS, TwinParams{}.cameraLatencyS);
}

TEST(Scenario, BadFieldsAreNamed) {
    auto json = minimal();
    json["twin"] = {{"camera_fsp", 60}};
    EXPECT_NE(rejection(json).find("twin.camera_fsp: unknown field; did you mean 'camera_fps'?"),
              std::string::npos)
        << rejection(json);
    json = minimal();
    json["twin"] = {{"camera_fps", -1}};
    EXPECT_NE(rejection(json).find("camera_fps"), std::string::npos);
    json["twin"] = {{"camera_image_noise_levels", -2}};
    EXPECT_NE(rejection(json).find("camera_image_noise_levels"), std::string::npos);
    json = minimal();
    json["pushes"] = {{{"t_s", 1.0}, {"vx_mps", 0.1}}};
    EXPECT_NE(rejection(json).find("pushes[0].vy_mps: missing"), std::string::npos);
    json = minimal();
    json["trajectory"] = {{"kind", "spiral"}, {"radius_m", 0.05}, {"period_s", 4}};
    EXPECT_NE(rejection(json).find("trajectory.kind"), std::string::npos);
    json = minimal();
    json.erase("duration_s");
    EXPECT_NE(rejection(json).find("duration_s: missing"), std::string::npos);
}

TEST(Scenario, SensorIsTheModelUnlessRenderedIsAsked) {
    auto json = minimal();
    EXPECT_FALSE(parseScenario(json, "t").renderedCamera);
    json["sensor"] = "rendered";
    EXPECT_TRUE(parseScenario(json, "t").renderedCamera);
    json["sensor"] = "x-ray";
    EXPECT_NE(rejection(json).find("sensor"), std::string::npos);
}

TEST(Scenario, SetpointChangesArePlannedMovesUnlessPlainStepsAreAsked) {
    auto json = minimal();
    EXPECT_TRUE(parseScenario(json, "t").plannedMoves);
    json["moves"] = "step";
    EXPECT_FALSE(parseScenario(json, "t").plannedMoves);
    json["moves"] = "teleport";
    EXPECT_NE(rejection(json).find("moves"), std::string::npos);
}

TEST(Scenario, LapsAreLearntOnlyWhenAskedAndOnlyOfATrajectory) {
    auto json = minimal();
    json["trajectory"] = {{"kind", "circle"}, {"radius_m", 0.05}, {"period_s", 4}};
    EXPECT_FALSE(parseScenario(json, "t").learnLaps);
    json["learn_laps"] = true;
    EXPECT_TRUE(parseScenario(json, "t").learnLaps);
    json.erase("trajectory");
    EXPECT_NE(rejection(json).find("learn_laps: learns the laps of a trajectory"),
              std::string::npos)
        << rejection(json);
    json["learn_laps"] = "yes";
    EXPECT_NE(rejection(json).find("learn_laps"), std::string::npos);
}

TEST(Scenario, SequencesAndPathEndsNeedVersionTwo) {
    auto json = minimal();
    json["sequence"] = {
        {{"x_m", 0.05}, {"y_m", 0.0}, {"dwell_s", 1.0}},
        {{"path", {{"kind", "circle"}, {"radius_m", 0.04}, {"period_s", 3}}}, {"laps", 2}}};
    EXPECT_NE(rejection(json).find("needs schema_version 2"), std::string::npos);
    json["schema_version"] = 2;
    const Scenario s = parseScenario(json, "t");
    ASSERT_EQ(s.sequence.size(), 2u);
    EXPECT_DOUBLE_EQ(s.sequence[0].dwellS, 1.0);
    EXPECT_EQ(s.sequence[1].laps, 2);
    json["sequence"][0]["tolerance_m"] = -1;
    EXPECT_NE(rejection(json).find("sequence"), std::string::npos);

    auto path = minimal();
    path["schema_version"] = 2;
    path["trajectory"] = {{"kind", "circle"}, {"radius_m", 0.05}, {"period_s", 2}, {"laps", 3}};
    const Scenario ending = parseScenario(path, "t");
    EXPECT_DOUBLE_EQ(*ending.trajectory->endS, 6.0);
    EXPECT_NEAR(ending.setpointAt(7.0).xM, 0.05, 1e-9);  // the end of lap 3, held
    EXPECT_EQ(ending.setpointAt(7.0).vyMps, 0.0);
    path["schema_version"] = 3;
    EXPECT_NE(rejection(path).find("schema_version"), std::string::npos);
}

TEST(Scenario, FileIsReadAndItsErrorsNameIt) {
    const std::string path = ballplate::testing::scratchPath("scenario.json");
    auto json = minimal();
    json["name"] = "from-file";
    std::ofstream(path) << json.dump();
    EXPECT_EQ(resolveScenario(path).name, "from-file");
    std::ofstream(path) << "{ not json";
    try {
        resolveScenario(path);
        FAIL();
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    }
}

TEST(Scenario, SameSeedSameRunAnotherSeedAnotherRun) {
    const auto rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    Scenario s = builtinScenario("push");
    s.durationS = 2.0;
    const SimRun a = runClosedLoop(rig, s, control::defaultControllerGains());
    const SimRun b = runClosedLoop(rig, s, control::defaultControllerGains());
    s.seed = 2;
    const SimRun c = runClosedLoop(rig, s, control::defaultControllerGains());
    ASSERT_EQ(a.samples.size(), b.samples.size());
    bool differs = false;
    for (std::size_t i = 0; i < a.samples.size(); ++i) {
        ASSERT_EQ(a.samples[i].ball.xM, b.samples[i].ball.xM) << i;
        ASSERT_EQ(a.samples[i].pulsesUs, b.samples[i].pulsesUs) << i;
        differs = differs || a.samples[i].ball.xM != c.samples[i].ball.xM;
    }
    EXPECT_TRUE(differs);
}

TEST(Scenario, BallStartingOffThePlateIsRefused) {
    const auto rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    auto json = minimal();
    json["ball"] = {{"x_m", 0.2}};
    EXPECT_THROW(runClosedLoop(rig, parseScenario(json, "t"), control::defaultControllerGains()),
                 config::ConfigError);
}

}  // namespace
}  // namespace ballplate::twin
