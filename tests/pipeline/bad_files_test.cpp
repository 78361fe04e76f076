// Every file reader against a corpus of bad files made from good ones: each number replaced by
// values of no physical sense, whole files cut short or nested deep. Each must either load or
// be refused with a ConfigError naming the file: never another exception, a crash or a hang.
// And no number takes 1e300: each has a physical range.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/gains_file.hpp"
#include "ballplate/pipeline/profile.hpp"
#include "ballplate/pipeline/recording_info.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/twin/scenario.hpp"
#include "ballplate/twin/twin_params.hpp"
#include "ballplate/vision/plate_board.hpp"

namespace ballplate {
namespace {

namespace fs = std::filesystem;
using Reader = std::function<void(const std::string&)>;

struct Format {
    std::string name;
    nlohmann::json good;
    Reader read;
};

std::vector<Format> formats() {
    const auto rig = config::readJsonFile(testing::sourcePath("calib/rig.json"));
    const auto board = config::readJsonFile(testing::sourcePath("calib/plate_board.json"));
    // Gains as a tune writes them: commands paced to the twin's servos too.
    control::ControllerGains tuned = control::defaultControllerGains();
    tuned.tiltRateLimitRadPerS = degToRad(353.0);
    pipeline::Profile profile;
    profile.calibrationFile = "calib/c270.yml";
    profile.settings.gains = tuned;
    const auto scenario = nlohmann::json::parse(R"({"schema_version": 1, "duration_s": 2.0,
        "ball": {"x_m": 0.06, "y_m": -0.04},
        "pushes": [{"t_s": 0.2, "vx_mps": 0.15, "vy_mps": 0.1}],
        "setpoints": [{"t_s": 1.0, "x_m": 0.02, "y_m": 0.0}]})");
    const std::string infoPath = ballplate::testing::scratchPath("ballplate_info.json");
    pipeline::LoopSnapshot seen;
    seen.feedKind = pipeline::FeedKind::Camera;
    seen.source = "camera:0";
    seen.camera = std::make_shared<vision::CameraCalibration>(pipeline::loadTwinAssets().camera);
    seen.levelReference = vision::LevelReference{};
    const config::RigConfig rigConfig = config::parseRigConfig(rig, "rig.json");
    pipeline::saveRecordingInfo(
        infoPath, pipeline::recordingInfoNow(rigConfig, "calib/rig.json",
                                             pipeline::LoopSettings::forRig(rigConfig), &seen));
    const auto info = config::readJsonFile(infoPath);
    fs::remove(infoPath);
    pipeline::saveGainsFile(infoPath, tuned, "tuned");
    const auto gains = config::readJsonFile(infoPath);
    fs::remove(infoPath);
    return {
        {"recording info", info,
         [](const std::string& p) { (void)pipeline::loadRecordingInfo(p); }},
        {"rig", rig, [](const std::string& p) { (void)config::loadRigConfig(p); }},
        {"board", board, [](const std::string& p) { (void)vision::loadPlateBoard(p); }},
        {"profile", nlohmann::json::parse(pipeline::profileToJson(profile)),
         [](const std::string& p) { (void)pipeline::loadProfile(p); }},
        {"twin", twin::twinParamsJson(twin::TwinParams{}),
         [](const std::string& p) { (void)twin::loadTwinParamsFile(p); }},
        {"scenario", scenario, [](const std::string& p) { (void)twin::loadScenarioFile(p); }},
        {"gains", gains, [](const std::string& p) { (void)pipeline::loadGainsFile(p); }},
    };
}

// Every numeric leaf's JSON pointer.
void numericLeaves(const nlohmann::json& j, const std::string& at, std::vector<std::string>* out) {
    if (j.is_number()) {
        out->push_back(at);
    } else if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            numericLeaves(it.value(), at + "/" + it.key(), out);
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i)
            numericLeaves(j[i], at + "/" + std::to_string(i), out);
    }
}

std::string lastRefusal;  // the reader's own words, for the ranges table

// "refused", "loaded", or what else happened.
std::string outcome(const Reader& read, const std::string& path) {
    try {
        read(path);
        return "loaded";
    } catch (const config::ConfigError& e) {
        lastRefusal = e.what();
        if (lastRefusal.rfind(path, 0) == 0)
            lastRefusal.erase(0, path.size() + 2);
        return std::string(e.what()).find(path) == std::string::npos ? "refused without the file"
                                                                     : "refused";
    } catch (const std::exception& e) {
        return std::string("threw ") + e.what();
    }
}

TEST(BadFiles, EveryReaderRefusesACorpusOfBadFilesCleanly) {
    const fs::path dir = fs::path(ballplate::testing::scratchPath("ballplate_bad_files"));
    fs::create_directories(dir);
    const std::vector<nlohmann::json> nonsense = {
        1e300, -1e300, 4294967299ULL, -4294967299LL, 0.5, "text", nullptr, nlohmann::json::array()};
    int files = 0, refused = 0;
    std::set<std::string> acceptedHuge;
    for (const Format& format : formats()) {
        const std::string path = (dir / (format.name + ".json")).string();
        std::ofstream(path) << format.good.dump(2);
        ASSERT_EQ(outcome(format.read, path), "loaded") << format.name << ": the good file";
        std::vector<std::string> leaves;
        numericLeaves(format.good, "", &leaves);
        for (const std::string& leaf : leaves) {
            for (const auto& value : nonsense) {
                nlohmann::json bad = format.good;
                bad[nlohmann::json::json_pointer(leaf)] = value;
                std::ofstream(path, std::ios::trunc) << bad.dump(2);
                const std::string result = outcome(format.read, path);
                ++files;
                refused += result == "refused";
                EXPECT_TRUE(result == "refused" || result == "loaded")
                    << format.name << leaf << " = " << value.dump() << ": " << result;
                if (result == "loaded" && value.is_number_float() && value.get<double>() > 1e299)
                    acceptedHuge.insert(format.name + leaf);
                // BALLPLATE_PRINT_RANGES=1: each field and what its reader says of 1e300, the
                // table in docs/file_formats.md.
                if (std::getenv("BALLPLATE_PRINT_RANGES") && result == "refused" &&
                    value.is_number_float() && value.get<double>() > 1e299)
                    std::cout << "| " << format.name << " | `" << leaf.substr(1) << "` | "
                              << lastRefusal << " |\n";
            }
        }
        // Whole-file faults: cut short, nested deep, empty, a FIFO.
        const std::string text = format.good.dump(2);
        std::ofstream(path, std::ios::trunc) << text.substr(0, text.size() / 2);
        EXPECT_EQ(outcome(format.read, path), "refused") << format.name << ": cut short";
        std::ofstream(path, std::ios::trunc) << std::string(100000, '[');
        EXPECT_EQ(outcome(format.read, path), "refused") << format.name << ": nested deep";
        std::ofstream(path, std::ios::trunc);
        EXPECT_EQ(outcome(format.read, path), "refused") << format.name << ": empty";
        fs::remove(path);
        ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
        EXPECT_EQ(outcome(format.read, path), "refused") << format.name << ": a FIFO";
        fs::remove(path);
        files += 4;
        refused += 4;
    }
    std::cout << files << " bad files, " << refused << " refused; fields taking 1e300:";
    for (const auto& field : acceptedHuge)
        std::cout << " " << field;
    std::cout << "\n";
    // Every number has a physical range: none of them takes 1e300.
    EXPECT_TRUE(acceptedHuge.empty());
    fs::remove_all(dir);
}

}  // namespace
}  // namespace ballplate
