#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/config/rig_config.hpp"

namespace ballplate::config {
namespace {

nlohmann::json shippedRig() {
    return readJsonFile(testing::sourcePath("calib/rig.json"));
}

// Expects parsing to fail with a message containing every fragment.
void expectRejected(const nlohmann::json& json, const std::vector<std::string>& fragments) {
    try {
        parseRigConfig(json, "rig.json");
        FAIL() << "accepted an invalid rig file";
    } catch (const ConfigError& e) {
        for (const auto& fragment : fragments) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    }
}

TEST(RigConfig, ShippedFileHoldsTheSpecGeometry) {
    const RigConfig rig = loadRigConfig(testing::sourcePath("calib/rig.json"));
    EXPECT_DOUBLE_EQ(rig.geometry.baseJointRadiusM, 0.10);
    EXPECT_DOUBLE_EQ(rig.geometry.plateJointRadiusM, 0.10);
    EXPECT_DOUBLE_EQ(rig.geometry.hornLengthM, 0.070);
    EXPECT_DOUBLE_EQ(rig.geometry.rodLengthM, 0.088);
    EXPECT_DOUBLE_EQ(rig.geometry.neutralHeightM, 0.10);
    EXPECT_NEAR(radToDeg(rig.tiltLimitRad), 20.0, 1e-12);
    EXPECT_EQ(rig.servos[0].hornLevelDeg, 22.0);
    EXPECT_EQ(rig.servos[1].hornLevelDeg, 10.0);
    EXPECT_EQ(rig.servos[2].hornLevelDeg, 12.0);
}

TEST(RigConfig, MissingFieldIsNamed) {
    auto json = shippedRig();
    json["geometry"].erase("rod_length_m");
    expectRejected(json, {"rig.json", "geometry.rod_length_m", "missing"});
}

TEST(RigConfig, NegativeLengthIsNamed) {
    auto json = shippedRig();
    json["geometry"]["horn_length_m"] = -0.07;
    expectRejected(json, {"geometry.horn_length_m", "positive"});
}

TEST(RigConfig, ImpossibleGeometryIsRefused) {
    auto json = shippedRig();
    json["geometry"]["rod_length_m"] = 0.01;  // legs far too short to hold the plate at 10 cm
    expectRejected(json, {"neutral_height_m", "cannot be level"});
}

TEST(RigConfig, DuplicateChannelIsNamed) {
    auto json = shippedRig();
    json["servos"][2]["channel"] = 0;
    expectRejected(json, {"servos[2].channel", "another servo"});
}

// A whole number too large for an int is refused, not wrapped (4294967299 would read as 3).
TEST(RigConfig, NumbersThatWouldWrapAreRefused) {
    auto json = shippedRig();
    json["servos"][0]["channel"] = 4294967299ULL;
    expectRejected(json, {"servos[0].channel", "too large"});
    json = shippedRig();
    json["schema_version"] = 4294967297ULL;
    expectRejected(json, {"schema_version", "too large"});
    json = shippedRig();
    json["servos"][1]["channel"] = -4294967295LL;
    expectRejected(json, {"servos[1].channel", "too large"});
}

TEST(RigConfig, ABallOfNoPhysicalSizeIsRefused) {
    auto json = shippedRig();
    json["ball_radius_m"] = 5.0;
    expectRejected(json, {"ball_radius_m", "0.002..0.1 m"});
}

TEST(RigConfig, TheBallsRollingDampingIsOptionalAndKeptWhenMeasured) {
    auto json = shippedRig();
    EXPECT_FALSE(parseRigConfig(json, "rig.json").rollingDampingPerS);  // absent: not measured
    json["rolling_damping_per_s"] = 0.35;
    const RigConfig measured = parseRigConfig(json, "rig.json");
    EXPECT_EQ(measured.rollingDampingPerS, 0.35);
    EXPECT_EQ(parseRigConfig(rigConfigJson(measured), "rig.json").rollingDampingPerS, 0.35);
    json["rolling_damping_per_s"] = -0.1;
    expectRejected(json, {"rolling_damping_per_s", "0..5 /s"});
    json["rolling_damping_per_s"] = "slow";
    expectRejected(json, {"rolling_damping_per_s"});
}

TEST(RigConfig, BadDirectionIsNamed) {
    auto json = shippedRig();
    json["servos"][1]["direction"] = 2;
    expectRejected(json, {"servos[1].direction"});
}

TEST(RigConfig, UnknownFieldIsATypoNotIgnored) {
    auto json = shippedRig();
    json["geometry"]["horn_lenght_m"] = 0.07;
    expectRejected(json, {"geometry.horn_lenght_m", "unknown"});
}

TEST(RigConfig, WrongSchemaVersionIsRefused) {
    auto json = shippedRig();
    json["schema_version"] = 99;
    expectRejected(json, {"schema_version", "99"});
}

TEST(RigConfig, NeutralOutsidePulseRangeIsRefused) {
    auto json = shippedRig();
    json["servos"][0]["pulse_max_us"] = 600.0;
    expectRejected(json, {"servos", "pulse range"});
}

TEST(RigConfig, SyntaxErrorNamesTheFile) {
    const std::string path = ballplate::testing::scratchPath("broken_rig.json");
    std::ofstream(path) << "{ \"schema_version\": 1, ";
    try {
        loadRigConfig(path);
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos);
    }
}

TEST(RigConfig, MissingFileIsNamed) {
    EXPECT_THROW(loadRigConfig("/nonexistent/rig.json"), ConfigError);
}

TEST(AtomicWrite, ReplacesTheFileWhole) {
    const std::string path = ballplate::testing::scratchPath("atomic.json");
    writeFileAtomically(path, "{\"a\": 1}");
    writeFileAtomically(path, "{\"a\": 2}");
    EXPECT_EQ(readJsonFile(path)["a"], 2);
    std::ifstream leftover(path + ".tmp");
    EXPECT_FALSE(leftover.good());
}

}  // namespace
}  // namespace ballplate::config

namespace ballplate::config {
namespace {

TEST(RigConfig, WrittenFileReadsBackTheSameAndKeepsTheOldOneAsBackup) {
    RigConfig config = parseRigConfig(readJsonFile(testing::sourcePath("calib/rig.json")), "rig");
    config.servos[1].hornLevelDeg = 11.375;
    config.servos[2].usPerDeg = 11.5;
    config.servos[0].channel = 4;
    config.cameraLatencyS = 0.085;
    const std::string dir = ballplate::testing::scratchPath("rig_save");
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/rig.json";
    std::filesystem::copy_file(testing::sourcePath("calib/rig.json"), path,
                               std::filesystem::copy_options::overwrite_existing);
    EXPECT_TRUE(saveRigConfig(path, config));  // there was one to keep
    const RigConfig back = loadRigConfig(path);
    EXPECT_EQ(rigConfigJson(back), rigConfigJson(config));
    EXPECT_DOUBLE_EQ(back.servos[1].hornLevelDeg, 11.375);
    EXPECT_EQ(back.servos[0].channel, 4);
    EXPECT_EQ(back.cameraLatencyS, 0.085);
    EXPECT_EQ(loadRigConfig(path + ".bak").servos[0].channel, 0);  // the file as it was
    EXPECT_FALSE(loadRigConfig(path + ".bak").cameraLatencyS);     // optional: absent there
    // A new file has nothing to keep, and no .bak appears.
    const std::string fresh = dir + "/fresh_rig.json";
    std::filesystem::remove(fresh);
    std::filesystem::remove(fresh + ".bak");
    EXPECT_FALSE(saveRigConfig(fresh, config));
    EXPECT_FALSE(std::filesystem::exists(fresh + ".bak"));
    auto json = rigConfigJson(config);
    json["camera_latency_s"] = 3.0;
    EXPECT_THROW(parseRigConfig(json, "rig.json"), ConfigError);
}

TEST(RigConfig, AFileTheLoaderWouldRefuseIsNeverWritten) {
    RigConfig config = parseRigConfig(readJsonFile(testing::sourcePath("calib/rig.json")), "rig");
    config.servos[1].channel = config.servos[0].channel;  // two servos on one channel
    const std::string dir = ballplate::testing::scratchPath("rig_refused");
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/rig.json";
    std::filesystem::copy_file(testing::sourcePath("calib/rig.json"), path,
                               std::filesystem::copy_options::overwrite_existing);
    const std::string before = readJsonFile(path).dump();
    EXPECT_THROW(saveRigConfig(path, config), ConfigError);
    EXPECT_EQ(readJsonFile(path).dump(), before);
    EXPECT_FALSE(std::filesystem::exists(path + ".bak"));
}

}  // namespace
}  // namespace ballplate::config
