#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <set>
#include <sstream>

#include "../test_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/profile.hpp"
#include "ballplate/pipeline/recording_info.hpp"
#include "ballplate/pipeline/telemetry_recorder.hpp"
#include "loop_fixture.hpp"

namespace ballplate::pipeline {
namespace {

using namespace testing_support;
namespace fs = std::filesystem;

fs::path tempFile(const std::string& name) {
    return ballplate::testing::scratchPath(name);
}

Profile sampleProfile() {
    Profile p;
    p.settings.ball.hsv = {170, 12, 100, 250, 40, 240};
    p.settings.ball.erodeIterations = 2;
    p.settings.ball.minRadiusPx = 9;
    p.settings.gains.x = control::PidGains::fromOperatorUnits(1.2, 0.1, 0.6, 0.02);
    p.settings.gains.y = control::PidGains::fromOperatorUnits(1.3, 0.0, 0.7, 0.02);
    p.settings.gains.estimator = {0.045, 0.2, 0.03, 0.25};
    p.settings.gains.moveTiltPerLoopDelayRad = degToRad(4.5);
    p.settings.gains.moveTiltShare = 0.6;
    p.settings.gains.tiltRateLimitRadPerS = degToRad(160.0);
    control::SequenceTarget target;
    target.point = {0.04, -0.02};
    target.dwellS = 1.5;
    control::SequenceTarget lapsRound;
    lapsRound.path =
        control::TrajectorySpec{control::TrajectoryKind::FigureEight, -0.02, 0.01, 0.04, 5.0};
    lapsRound.laps = 3;
    lapsRound.timeoutS = 20.0;
    p.settings.target.sequence = {target, lapsRound};
    p.settings.plannedMoves = false;
    p.settings.learnLaps = true;
    p.settings.tiltLimitRad = degToRad(12.0);
    p.settings.trimUs = {5.0, -3.0, 0.0};
    p.camera = {FeedKind::Camera, 1, 1280, 720, 60.0, ""};
    p.calibrationFile = "calib/c270.yml";
    vision::LevelReference level;
    level.boardToCamera = cv::Matx33d(1, 0, 0, 0, 0.8, -0.6, 0, 0.6, 0.8);  // 37° about x
    level.date = "2026-12-12";
    p.levelReference = level;
    return p;
}

TEST(Profile, RoundTripsEverySetting) {
    const fs::path file = tempFile("profile.json");
    saveProfile(file.string(), sampleProfile());
    const Profile p = loadProfile(file.string());
    EXPECT_EQ(p.settings.ball.hsv.hueMin, 170);
    EXPECT_EQ(p.settings.ball.hsv.hueMax, 12);
    EXPECT_EQ(p.settings.ball.hsv.valMax, 240);
    EXPECT_EQ(p.settings.ball.erodeIterations, 2);
    EXPECT_DOUBLE_EQ(p.settings.ball.minRadiusPx, 9.0);
    EXPECT_NEAR(p.settings.gains.x.kpDegPerCm(), 1.2, 1e-12);
    EXPECT_NEAR(p.settings.gains.x.kiDegPerCmS(), 0.1, 1e-12);
    EXPECT_NEAR(p.settings.gains.y.kdDegSPerCm(), 0.7, 1e-12);
    EXPECT_DOUBLE_EQ(p.settings.gains.y.derivativeFilterS, 0.02);
    EXPECT_TRUE((p.settings.gains.estimator == control::EstimatorTuning{0.045, 0.2, 0.03, 0.25}));
    EXPECT_NEAR(radToDeg(p.settings.gains.moveTiltPerLoopDelayRad), 4.5, 1e-12);
    EXPECT_NEAR(p.settings.gains.moveTiltShare, 0.6, 1e-12);
    ASSERT_TRUE(p.settings.gains.tiltRateLimitRadPerS);
    EXPECT_NEAR(radToDeg(*p.settings.gains.tiltRateLimitRadPerS), 160.0, 1e-9);
    ASSERT_EQ(p.settings.target.sequence.size(), 2u);
    EXPECT_TRUE(p.settings.target.sequence == sampleProfile().settings.target.sequence);
    EXPECT_FALSE(p.settings.plannedMoves);
    EXPECT_TRUE(p.settings.learnLaps);
    EXPECT_NEAR(radToDeg(p.settings.tiltLimitRad), 12.0, 1e-12);
    EXPECT_DOUBLE_EQ(p.settings.trimUs[1], -3.0);
    EXPECT_EQ(p.camera.source, FeedKind::Camera);
    EXPECT_EQ(p.camera.width, 1280);
    EXPECT_DOUBLE_EQ(p.camera.fps, 60.0);
    EXPECT_EQ(p.calibrationFile, "calib/c270.yml");
    ASSERT_TRUE(p.levelReference.has_value());
    EXPECT_LT(
        cv::norm(p.levelReference->boardToCamera - cv::Matx33d(1, 0, 0, 0, 0.8, -0.6, 0, 0.6, 0.8)),
        1e-12);
    EXPECT_EQ(p.levelReference->date, "2026-12-12");
    fs::remove(file);
}

// Each kind of bad file is refused with a message naming the field, never half-applied.
TEST(Profile, RefusesBadFilesNamingTheProblem) {
    const std::string good = profileToJson(sampleProfile());
    auto refused = [&](const std::string& text) {
        const fs::path file = tempFile("bad_profile.json");
        std::ofstream(file) << text;
        try {
            loadProfile(file.string());
        } catch (const config::ConfigError& e) {
            fs::remove(file);
            return std::string(e.what());
        }
        fs::remove(file);
        return std::string("accepted");
    };
    auto replaced = [&](const std::string& from, const std::string& to) {
        std::string text = good;
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        return text.replace(at, from.size(), to);
    };
    EXPECT_NE(refused("{ not json").find("bad_profile.json"), std::string::npos);
    EXPECT_NE(
        refused(replaced("\"schema_version\": 1", "\"schema_version\": 2")).find("schema_version"),
        std::string::npos);
    EXPECT_NE(refused(replaced("\"hue_min\": 170", "\"hue_min\": 300")).find("hue"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"erode\"", "\"erosion\"")).find("ball.erode"), std::string::npos);
    // A slip in a key's name is named with the key meant; a key like no other is only unknown.
    const std::string slip =
        refused(replaced("\"kp_deg_per_cm\": 1.2", "\"kp_deg_per_cm\": 1.2, \"kp_deg_cm\": 1.3"));
    EXPECT_NE(slip.find("kp_deg_cm: unknown field; did you mean 'kp_deg_per_cm'?"),
              std::string::npos)
        << slip;
    const std::string stranger =
        refused(replaced("\"kp_deg_per_cm\": 1.2", "\"kp_deg_per_cm\": 1.2, \"colour\": 3"));
    EXPECT_NE(stranger.find("colour: unknown field"), std::string::npos) << stranger;
    EXPECT_EQ(stranger.find("did you mean"), std::string::npos) << stranger;
    EXPECT_NE(refused(replaced("\"tilt_limit_deg\": 12.0", "\"tilt_limit_deg\": 35"))
                  .find("tilt_limit_deg"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"kp_deg_per_cm\": 1.2", "\"kp_deg_per_cm\": -1")).find("gains"),
              std::string::npos);
    EXPECT_NE(
        refused(replaced("\"acceleration_noise_mps2\": 0.2", "\"acceleration_noise_mps2\": 0.0"))
            .find("gains.estimator"),
        std::string::npos);
    EXPECT_NE(
        refused(replaced("\"bias_drift_mps2_per_root_s\"", "\"bias_drift\"")).find("bias_drift"),
        std::string::npos);
    EXPECT_NE(refused(replaced("\"move_tilt_per_loop_delay_deg\": 4.5",
                               "\"move_tilt_per_loop_delay_deg\": 0.1"))
                  .find("a move's tilt per loop delay must be 0.5..20 deg"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"move_tilt_share_pct\": 60.0", "\"move_tilt_share_pct\": 90"))
                  .find("a move's share of the tilt must be 20..75 %"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"tilt_rate_limit_deg_per_s\": 160.0",
                               "\"tilt_rate_limit_deg_per_s\": 1"))
                  .find("the tilt rate limit must be 10..5000 deg/s"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"source\": \"camera\"", "\"source\": \"webcam\"")).find("source"),
              std::string::npos);
    EXPECT_NE(refused(replaced("0.8,", "0.9,")).find("level_reference.board_to_camera"),
              std::string::npos);
    // Numbers with no physical sense, and files that are not there (safety rule 12).
    EXPECT_NE(refused(replaced("\"kp_deg_per_cm\": 1.2", "\"kp_deg_per_cm\": 1e300"))
                  .find("above 50 deg/cm"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"fps\": 60.0", "\"fps\": 0.25")).find("camera.fps"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"width\": 1280", "\"width\": 4294967296")).find("camera.width"),
              std::string::npos);
    EXPECT_NE(refused(replaced("\"calib/c270.yml\"", "\"calib/no_such_camera.yml\""))
                  .find("does not exist"),
              std::string::npos);
}

// A profile written before the estimator, the move's turn and share of the tilt, the held share or
// the tilt rate limit were tuned loads with their defaults.
TEST(Profile, AnOlderProfileWithoutEstimatorSettingsGetsTheDefaults) {
    nlohmann::json json = nlohmann::json::parse(profileToJson(sampleProfile()));
    json["gains"].erase("estimator");
    json["gains"].erase("move_tilt_per_loop_delay_deg");
    json["gains"].erase("move_tilt_share_pct");
    json["gains"].erase("tilt_rate_limit_deg_per_s");
    const fs::path file = tempFile("old_profile.json");
    {
        // Written before the held share: the estimator's other values, the share's default.
        nlohmann::json olderEstimator = nlohmann::json::parse(profileToJson(sampleProfile()));
        olderEstimator["gains"]["estimator"].erase("held_bias_drift_share");
        std::ofstream(file) << olderEstimator.dump();
        const control::EstimatorTuning e = loadProfile(file.string()).settings.gains.estimator;
        EXPECT_DOUBLE_EQ(e.biasDriftMps2PerRootS, 0.03);
        EXPECT_DOUBLE_EQ(e.heldBiasDriftShare, control::EstimatorTuning{}.heldBiasDriftShare);
    }
    std::ofstream(file) << json.dump();
    const Profile p = loadProfile(file.string());
    EXPECT_TRUE((p.settings.gains.estimator == control::EstimatorTuning{}));
    EXPECT_DOUBLE_EQ(p.settings.gains.moveTiltPerLoopDelayRad, control::kMoveTiltPerLoopDelayRad);
    EXPECT_DOUBLE_EQ(p.settings.gains.moveTiltShare, control::kMoveTiltShare);
    EXPECT_FALSE(p.settings.gains.tiltRateLimitRadPerS);  // no pace: as before it existed
    EXPECT_NEAR(p.settings.gains.x.kpDegPerCm(), 1.2, 1e-12);
    fs::remove(file);
}

TEST(Profile, SaveReplacesTheFileWhole) {
    const fs::path file = tempFile("atomic_profile.json");
    std::ofstream(file) << "old";
    saveProfile(file.string(), sampleProfile());
    EXPECT_NO_THROW(loadProfile(file.string()));
    for (const auto& entry : fs::directory_iterator(file.parent_path()))
        EXPECT_EQ(entry.path().string().find("atomic_profile.json."), std::string::npos)
            << "temporary left behind: " << entry.path();
    Profile broken = sampleProfile();
    broken.settings.ball.hsv.satMin = 999;
    EXPECT_THROW(saveProfile(file.string(), broken), config::ConfigError);
    EXPECT_EQ(loadProfile(file.string()).settings.ball.hsv.satMin, 100);  // untouched
    fs::remove(file);
}

// The frames in a recorded video, each checked to be the twin camera's 1280×720 (-1: the file
// cannot be opened).
int videoFramesOfTheTwinsSize(const fs::path& video) {
    cv::VideoCapture capture(video.string());
    if (!capture.isOpened())
        return -1;
    cv::Mat frame;
    int frames = 0;
    while (capture.read(frame)) {
        EXPECT_EQ(frame.size(), cv::Size(1280, 720));
        ++frames;
    }
    return frames;
}

// Every tick is a row with the snapshot's values; the raw video has every frame.
TEST(TelemetryRecorder, WritesEveryTickAndTheRawVideo) {
    const fs::path csv = tempFile("telemetry.csv");
    const fs::path video = tempFile("telemetry.avi");
    auto loop = twinLoop();
    std::vector<LoopSnapshot> seen;
    {
        TelemetryRecorder recorder(csv.string(), video.string(), 30.0, cv::Size(1280, 720));
        for (int i = 0; i < 20; ++i) {
            seen.push_back(loop->tick(LoopSettings{}).value());
            recorder.record(seen.back());
        }
        // Finished means complete on disk, even with the recorder still held (as the loop may
        // hold it for a moment), and later ticks are not written.
        recorder.finish();
        recorder.record(seen.back());
        EXPECT_EQ(recorder.written(), 20u);
    }
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, TelemetryRecorder::header());
    int rows = 0;
    while (std::getline(in, line)) {
        std::stringstream fields(line);
        std::string timeS, mode, found, x;
        std::getline(fields, timeS, ',');
        std::getline(fields, mode, ',');
        std::getline(fields, found, ',');
        std::getline(fields, x, ',');
        EXPECT_NEAR(std::stod(timeS), seen[rows].timeS, 1e-6);
        EXPECT_EQ(mode, "2");  // balance
        EXPECT_NEAR(std::stod(x), seen[rows].ballXM, 1e-6);
        ++rows;
    }
    EXPECT_EQ(rows, 20);
    EXPECT_EQ(videoFramesOfTheTwinsSize(video), 20);
    fs::remove(csv);
    fs::remove(video);
}

// The rules PlotJuggler's CSV loader reads a file by (plugins/DataLoadCSV/csv_parser.cpp): one
// delimiter, a header of names (not numbers) without duplicates, the same column count on every
// row, values that parse as numbers (anything else becomes a string series), and a time column
// that never goes back. Ours also puts the time first and a unit in every measured name.
TEST(TelemetryRecorder, ItsCsvIsWhatPlotJugglersLoaderReadsAsNumbers) {
    const fs::path csv = tempFile("plotjuggler.csv");
    auto loop = twinLoop();
    {
        TelemetryRecorder recorder(csv.string(), "", 30.0, cv::Size());
        LoopSettings manual;
        manual.mode = LoopMode::Manual;
        for (int i = 0; i < 30; ++i)
            recorder.record(loop->tick(i < 15 ? LoopSettings{} : manual).value());
    }
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    std::stringstream header(line);
    for (std::string name; std::getline(header, name, ',');)
        names.push_back(name);
    ASSERT_GE(names.size(), 10u);
    EXPECT_EQ(names.front(), "time_s");
    const std::set<std::string> unique(names.begin(), names.end());
    EXPECT_EQ(unique.size(), names.size()) << line;
    const std::vector<std::string> units{"_s", "_m", "_rad", "_us"};
    for (const std::string& name : names) {
        char* end = nullptr;
        std::strtod(name.c_str(), &end);
        EXPECT_NE(end, name.c_str() + name.size()) << name << " reads as a number";
        const bool hasUnit = std::any_of(units.begin(), units.end(), [&](const std::string& u) {
            return name.size() > u.size() && name.compare(name.size() - u.size(), u.size(), u) == 0;
        });
        EXPECT_TRUE(hasUnit || name == "ball_found" || name == "mode_code") << name;
    }
    double lastTimeS = -1.0;
    std::set<double> modes;
    int rows = 0;
    while (std::getline(in, line)) {
        std::stringstream fields(line);
        std::vector<double> values;
        for (std::string cell; std::getline(fields, cell, ',');) {
            char* end = nullptr;
            values.push_back(std::strtod(cell.c_str(), &end));
            EXPECT_TRUE(!cell.empty() && end == cell.c_str() + cell.size())
                << "row " << rows << ": '" << cell << "' is not a number";
        }
        ASSERT_EQ(values.size(), names.size()) << "row " << rows;
        EXPECT_GE(values[0], lastTimeS) << "time went back at row " << rows;
        lastTimeS = values[0];
        modes.insert(values[1]);
        ++rows;
    }
    EXPECT_EQ(rows, 30);
    EXPECT_EQ(modes, (std::set<double>{1.0, 2.0}));  // balance, then manual
    fs::remove(csv);
}

// Recording asked for before the first frame has been seen (the window on a loaded machine):
// the video takes the first frame's size.
TEST(TelemetryRecorder, StartedBeforeAnyFrameTakesTheFirstFramesSize) {
    const fs::path csv = tempFile("early.csv");
    const fs::path video = tempFile("early.avi");
    auto loop = twinLoop();
    {
        TelemetryRecorder recorder(csv.string(), video.string(), 30.0, cv::Size());
        for (int i = 0; i < 5; ++i)
            recorder.record(loop->tick(LoopSettings{}).value());
        recorder.finish();
        EXPECT_EQ(recorder.videoProblem(), "");
    }
    EXPECT_EQ(videoFramesOfTheTwinsSize(video), 5);
    fs::remove(csv);
    fs::remove(video);
}

TEST(TelemetryRecorder, RefusesAPlaceItCannotWrite) {
    EXPECT_THROW(TelemetryRecorder("/nonexistent/dir/t.csv", "", 30.0, {}), config::ConfigError);
}

// What a recording says it came from, as the window writes it: read back whole, and an edited
// rig (or one that is not a rig) refused.
TEST(RecordingInfo, RoundTripsAndCatchesAnEditedRig) {
    const config::RigConfig rig = testing_support::shippedRig();
    LoopSettings settings = LoopSettings::forRig(rig);
    settings.gains.x = control::PidGains::fromOperatorUnits(0.9, 0.05, 0.8, 0.02);
    settings.gains.estimator.actuationDelayS = 0.08;
    LoopSnapshot seen;
    seen.feedKind = FeedKind::Camera;
    seen.source = "camera:2";
    seen.rigKind = rig::RigKind::Serial;
    seen.link.firmwareVersion = "ballplate-fw 9.9";
    seen.camera =
        std::make_shared<vision::CameraCalibration>(testing_support::shippedAssets().camera);
    vision::LevelReference level;
    level.boardToCamera = cv::Matx33d(1, 0, 0, 0, 0.8, -0.6, 0, 0.6, 0.8);
    seen.levelReference = level;
    RecordingInfo info = recordingInfoNow(rig, "calib/rig.json", settings, &seen);
    info.csvFile = "run.csv";
    info.rows = 1234;
    const fs::path file = tempFile("run.json");
    saveRecordingInfo(file.string(), info);

    const RecordingInfo back = loadRecordingInfo(file.string());
    EXPECT_FALSE(back.appVersion.empty());
    EXPECT_EQ(back.appVersion, info.appVersion);
    EXPECT_EQ(back.firmwareVersion, "ballplate-fw 9.9");
    EXPECT_EQ(back.sourceKind, "camera");
    EXPECT_EQ(back.sourceName, "camera:2");
    EXPECT_EQ(back.rig, config::rigConfigJson(rig));
    EXPECT_EQ(back.rigSha256.size(), 64u);
    EXPECT_NEAR(back.gains.x.kpDegPerCm(), 0.9, 1e-12);
    EXPECT_DOUBLE_EQ(back.gains.estimator.actuationDelayS, 0.08);
    ASSERT_TRUE(back.calibration);
    EXPECT_EQ(back.calibration->cameraMatrix, seen.camera->cameraMatrix);
    EXPECT_EQ(back.calibration->imageSize, seen.camera->imageSize);
    ASSERT_TRUE(back.levelReference);
    EXPECT_EQ(back.levelReference->boardToCamera, level.boardToCamera);
    EXPECT_EQ(back.rows, 1234u);
    EXPECT_EQ(recordingInfoPath("/data/run.avi"), "/data/run.json");
    const auto beside = recordingInfoBeside((file.parent_path() / file.stem()).string() + ".avi");
    ASSERT_TRUE(beside);
    EXPECT_EQ(beside->rigSha256, back.rigSha256);
    EXPECT_NE(describeRecording(back).find("calib/rig.json"), std::string::npos);

    nlohmann::json edited = config::readJsonFile(file.string());
    edited["rig"]["content"]["limits"]["tilt_limit_deg"] = 25.0;
    std::ofstream(file, std::ios::trunc) << edited.dump();
    try {
        (void)loadRecordingInfo(file.string());
        ADD_FAILURE() << "an edited rig was taken";
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("rig.sha256: does not match"), std::string::npos)
            << e.what();
    }
    fs::remove(file);
    EXPECT_FALSE(recordingInfoBeside(file.string() + ".avi"));  // none: nothing to say
}

// The event log hears what the operator changed, in operator units, and nothing that did not
// change (a jog or a click on the top view is not news).
TEST(LoopSettings, ChangesAreSaidInOperatorUnitsAndOnlyWhatChanged) {
    const LoopSettings before = LoopSettings::forRig(testing_support::shippedRig());
    LoopSettings after = before;
    EXPECT_TRUE(settingsChanges(before, after).empty());
    after.manualTilt = {0.05, 0.0};
    after.target.point.xM = 0.04;
    after.mode = LoopMode::Manual;
    EXPECT_TRUE(settingsChanges(before, after).empty());
    after.gains.x = control::PidGains::fromOperatorUnits(0.9, before.gains.x.kiDegPerCmS(),
                                                         before.gains.x.kdDegSPerCm(),
                                                         before.gains.x.derivativeFilterS);
    after.tiltLimitRad = degToRad(12.0);
    after.trimUs[1] = -4.0;
    after.plannedMoves = !before.plannedMoves;
    after.learnLaps = !before.learnLaps;
    const auto changes = settingsChanges(before, after);
    ASSERT_EQ(changes.size(), 5u);
    char kp[64];
    std::snprintf(kp, sizeof kp, "x Kp %.3f → 0.900 deg/cm", before.gains.x.kpDegPerCm());
    EXPECT_EQ(changes[0], kp);
    EXPECT_EQ(changes[1], "tilt limit 20.00 → 12.00°");
    EXPECT_EQ(changes[2], before.plannedMoves ? "moves as plain steps" : "moves planned");
    EXPECT_EQ(changes[3], before.learnLaps ? "paths not learnt" : "paths learnt lap by lap");
    EXPECT_EQ(changes[4], "servo 2 trim 0.0 → -4.0 µs");
}

}  // namespace
}  // namespace ballplate::pipeline
