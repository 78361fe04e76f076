#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../run_ballplate.hpp"
#include "../test_paths.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/recording_info.hpp"
#include "ballplate/vision/camera_calibration.hpp"

// `vision` on rendered frames, recordings and the twin's camera.
namespace {

using ballplate::testing::Outcome;
using ballplate::testing::runBallplate;

// Every row's cells, the header left out.
std::vector<std::vector<std::string>> readCells(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    std::vector<std::vector<std::string>> rows;
    while (std::getline(in, line)) {
        std::vector<std::string> row;
        std::stringstream cells(line);
        for (std::string cell; std::getline(cells, cell, ',');)
            row.push_back(cell);
        if (!line.empty() && line.back() == ',')
            row.emplace_back();  // an empty last cell
        rows.push_back(row);
    }
    return rows;
}

// The numeric columns render's truth and vision share (frame … y_mm), as numbers.
std::vector<std::vector<double>> readCsv(const std::string& path) {
    std::vector<std::vector<double>> rows;
    for (const auto& cells : readCells(path)) {
        std::vector<double> row;
        for (std::size_t i = 0; i < std::min<std::size_t>(cells.size(), 9); ++i)
            row.push_back(std::stod(cells[i]));
        rows.push_back(row);
    }
    return rows;
}

// `render` writes what the twin's camera sees and the truth; `vision` must recover it.
TEST(Cli, VisionRecoversWhatRenderDrew) {
    const std::string dir = ballplate::testing::scratchPath("ballplate_rendered");
    std::filesystem::remove_all(dir);  // no frames of an earlier run may be read
    const std::string scenario = ballplate::testing::scratchPath("short_push.json");
    std::ofstream(scenario) << R"({"schema_version": 1, "duration_s": 1.0,
        "ball": {"x_m": 0.06, "y_m": -0.04}, "pushes": [{"t_s": 0.2, "vx_mps": 0.15, "vy_mps": 0.1}]})";
    ASSERT_EQ(runBallplate("render --scenario " + scenario + " --out " + dir).exitCode, 0);
    const Outcome vision = runBallplate("vision --source " + dir + " --calib " + dir +
                                        "/camera.yml --csv " + dir + "/seen.csv");
    ASSERT_EQ(vision.exitCode, 0) << vision.out;
    const auto truth = readCsv(dir + "/truth.csv");
    const auto seen = readCsv(dir + "/seen.csv");
    ASSERT_EQ(truth.size(), 31u);  // 1 s at 30 fps, frame 0 included
    ASSERT_EQ(seen.size(), truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
        ASSERT_EQ(seen[i][1], 1) << "plate lost in frame " << i;
        ASSERT_EQ(seen[i][6], 1) << "ball lost in frame " << i;
        EXPECT_NEAR(seen[i][2], truth[i][2], 0.5) << "alpha, frame " << i;
        EXPECT_NEAR(seen[i][3], truth[i][3], 0.5) << "beta, frame " << i;
        EXPECT_NEAR(std::hypot(seen[i][7] - truth[i][7], seen[i][8] - truth[i][8]), 0.0, 1.5)
            << "ball, frame " << i;
    }
}

// Each row says how its pose came about, the end of the run counts the refusals by reason, and
// a stream is gated as the live loop gates it: a frame whose board is swapped for one seen 40°
// away is a jump no plate makes, refused as such, while judged alone (--stills) it is a pose.
TEST(Cli, VisionSaysHowEachPoseCameAboutAndWhyOneWasRefused) {
    const std::string dir = ballplate::testing::scratchPath("ballplate_reasons");
    std::filesystem::remove_all(dir);
    const std::string scenario = ballplate::testing::scratchPath("reasons.json");
    std::ofstream(scenario) << R"({"schema_version": 2, "duration_s": 0.3,
        "ball": {"x_m": 0.03, "y_m": 0.02}})";
    ASSERT_EQ(runBallplate("render --scenario " + scenario + " --out " + dir).exitCode, 0);
    // Frame 5 as a camera turned 12° about its vertical axis would see it (the homography
    // K·R·K⁻¹), and frame 7 a blank: the turn in 1/30 s is faster than any plate turns (300°/s),
    // the blank has no board.
    const auto camera = ballplate::vision::loadCameraCalibration(dir + "/camera.yml");
    const cv::Mat k(camera.cameraMatrix);
    cv::Mat r;
    cv::Rodrigues(cv::Vec3d(0, 12 * CV_PI / 180, 0), r);
    const cv::Mat still = cv::imread(dir + "/frame_00005.png");
    ASSERT_FALSE(still.empty());
    cv::Mat turned;
    cv::warpPerspective(still, turned, k * r * k.inv(), still.size(), cv::INTER_LINEAR,
                        cv::BORDER_REPLICATE);
    ASSERT_TRUE(cv::imwrite(dir + "/frame_00005.png", turned));
    ASSERT_TRUE(
        cv::imwrite(dir + "/frame_00007.png", cv::Mat(still.size(), CV_8UC3, cv::Scalar::all(90))));
    const std::string calib = dir + "/camera.yml";
    const Outcome stream =
        runBallplate("vision --source " + dir + " --calib " + calib + " --csv " + dir + "/s.csv");
    ASSERT_EQ(stream.exitCode, 0) << stream.out;
    const auto rows = readCells(dir + "/s.csv");
    ASSERT_EQ(rows.size(), 10u);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        ASSERT_EQ(rows[i].size(), 13u) << "row " << i;
        if (i == 5 || i == 7)
            continue;
        EXPECT_EQ(rows[i][1], "1") << "row " << i;
        EXPECT_EQ(rows[i][9], "corners") << "row " << i;
        EXPECT_EQ(rows[i][10], rows[i][4]) << "all the corners seen are used, row " << i;
        EXPECT_EQ(rows[i][12], "") << "row " << i;
    }
    EXPECT_EQ(rows[5][1], "0");
    EXPECT_EQ(rows[5][9], "held");
    EXPECT_EQ(rows[5][10], "0");
    EXPECT_EQ(rows[5][11], "") << "no pose, no doubt of one";
    EXPECT_EQ(rows[5][12], "the plate cannot turn that fast");
    EXPECT_EQ(rows[7][9], "held");
    EXPECT_NE(rows[7][12], "");
    EXPECT_NE(stream.out.find("ballplate vision: 10 frames, 8 with a pose, 2 without: "),
              std::string::npos)
        << stream.out;
    EXPECT_NE(stream.out.find("the plate cannot turn that fast 1"), std::string::npos)
        << stream.out;
    const Outcome alone = runBallplate("vision --source " + dir + " --calib " + calib +
                                       " --stills --csv " + dir + "/a.csv");
    ASSERT_EQ(alone.exitCode, 0) << alone.out;
    const auto stillRows = readCells(dir + "/a.csv");
    ASSERT_EQ(stillRows.size(), 10u);
    EXPECT_EQ(stillRows[5][1], "1");
    EXPECT_EQ(stillRows[5][9], "corners");
    EXPECT_EQ(stillRows[7][9], "none");
    std::filesystem::remove_all(dir);
}

// A board file that does not match the print is said, not a run of plate=0 rows that exits 0:
// the wrong dictionary names the one printed, the wrong size the size the markers fit.
TEST(Cli, VisionSaysWhenTheBoardFileDoesNotMatchThePrint) {
    const std::string dir = ballplate::testing::scratchPath("ballplate_mismatch");
    std::filesystem::remove_all(dir);
    const std::string scenario = ballplate::testing::scratchPath("mismatch.json");
    std::ofstream(scenario) << R"({"schema_version": 2, "duration_s": 0.1})";
    ASSERT_EQ(runBallplate("render --scenario " + scenario + " --out " + dir).exitCode, 0);
    nlohmann::json board;
    std::ifstream(ballplate::testing::sourcePath("calib/plate_board.json")) >> board;
    auto visionWith = [&](const std::string& name, const nlohmann::json& file) {
        std::ofstream(dir + "/" + name) << file.dump();
        return runBallplate("vision --source " + dir + " --calib " + dir + "/camera.yml --board " +
                            dir + "/" + name + " --csv " + dir + "/rows.csv");
    };
    nlohmann::json otherDictionary = board;
    otherDictionary["dictionary"] = "DICT_6X6_250";
    const Outcome dictionary = visionWith("six.json", otherDictionary);
    EXPECT_EQ(dictionary.exitCode, 65) << dictionary.out;
    EXPECT_NE(dictionary.out.find("no frame showed the board"), std::string::npos)
        << dictionary.out;
    EXPECT_NE(dictionary.out.find("no DICT_6X6_250 markers, but 12 of DICT_4X4_50"),
              std::string::npos)
        << dictionary.out;
    EXPECT_EQ(readCsv(dir + "/rows.csv").size(), 4u) << "the rows are written all the same";
    nlohmann::json otherSize = board;
    otherSize["squares_x"] = 7;
    const Outcome size = visionWith("seven.json", otherSize);
    EXPECT_EQ(size.exitCode, 65) << size.out;
    EXPECT_NE(size.out.find("board 7×5 expected, the markers fit 5×5"), std::string::npos)
        << size.out;
    std::filesystem::remove_all(dir);
}

// A recording the window made names its camera in the info beside it: `vision` then needs no
// --calib and sees what it sees with --calib; without that info it asks for one.
TEST(Cli, VisionTakesARecordingsOwnCalibrationFromItsInfo) {
    const std::string dir = ballplate::testing::scratchPath("ballplate_recorded");
    std::filesystem::remove_all(dir);
    const std::string scenario = ballplate::testing::scratchPath("recorded.json");
    std::ofstream(scenario) << R"({"schema_version": 2, "duration_s": 0.3,
        "ball": {"x_m": 0.03, "y_m": 0.02}})";
    ASSERT_EQ(runBallplate("render --scenario " + scenario + " --out " + dir).exitCode, 0);
    const Outcome asked = runBallplate("vision --source " + dir + " --csv " + dir + "/a.csv");
    EXPECT_EQ(asked.exitCode, 64);
    EXPECT_NE(asked.out.find("--calib FILE is needed"), std::string::npos) << asked.out;

    const auto rig =
        ballplate::config::loadRigConfig(ballplate::testing::sourcePath("calib/rig.json"));
    ballplate::pipeline::LoopSnapshot seen;
    seen.feedKind = ballplate::pipeline::FeedKind::Twin;
    seen.camera = std::make_shared<ballplate::vision::CameraCalibration>(
        ballplate::vision::loadCameraCalibration(dir + "/camera.yml"));
    ballplate::pipeline::saveRecordingInfo(
        ballplate::pipeline::recordingInfoPath(dir),
        ballplate::pipeline::recordingInfoNow(
            rig, "", ballplate::pipeline::LoopSettings::forRig(rig), &seen));
    const Outcome own = runBallplate("vision --source " + dir + " --csv " + dir + "/own.csv");
    ASSERT_EQ(own.exitCode, 0) << own.out;
    EXPECT_NE(own.out.find("using the calibration " + dir + " was recorded with"),
              std::string::npos)
        << own.out;
    const Outcome given = runBallplate("vision --source " + dir + " --calib " + dir +
                                       "/camera.yml --csv " + dir + "/given.csv");
    ASSERT_EQ(given.exitCode, 0) << given.out;
    const auto ownRows = readCsv(dir + "/own.csv");
    ASSERT_EQ(ownRows.size(), 10u);  // 0.3 s at 30 fps, frame 0 included
    EXPECT_EQ(ownRows, readCsv(dir + "/given.csv"));
    for (const auto& row : ownRows)
        EXPECT_EQ(row[1], 1);  // the plate, every frame
    std::filesystem::remove(ballplate::pipeline::recordingInfoPath(dir));
}

// Output on failure (safety rule 12): a failed run leaves the CSV it was given as it was, and a
// CSV that cannot be written fails the run instead of losing every row quietly.
TEST(Cli, VisionWritesItsCsvOnlyWholeAndSaysWhenItCannot) {
    const std::string dir = ballplate::testing::scratchPath("ballplate_csv_out");
    std::filesystem::remove_all(dir);
    const std::string scenario = ballplate::testing::scratchPath("csv_out.json");
    std::ofstream(scenario) << R"({"schema_version": 1, "duration_s": 0.2})";
    ASSERT_EQ(runBallplate("render --scenario " + scenario + " --out " + dir).exitCode, 0);
    const std::string rows = dir + "/rows.csv";
    std::ofstream(rows) << "keep me\n";
    const Outcome failed =
        runBallplate("vision --source " + dir + " --calib " + dir + "/camera.yml --csv " + rows +
                     " --capture-level " + dir + "/level.yml --level-frames 100");
    EXPECT_NE(failed.exitCode, 0);
    std::stringstream kept;
    kept << std::ifstream(rows).rdbuf();
    EXPECT_EQ(kept.str(), "keep me\n") << failed.out;
    const Outcome full =
        runBallplate("vision --source " + dir + " --calib " + dir + "/camera.yml --csv /dev/full");
    EXPECT_NE(full.exitCode, 0);
    EXPECT_NE(full.out.find("/dev/full: write failed"), std::string::npos) << full.out;
    const Outcome good =
        runBallplate("vision --source " + dir + " --calib " + dir + "/camera.yml --csv " + rows);
    ASSERT_EQ(good.exitCode, 0) << good.out;
    EXPECT_EQ(readCsv(rows).size(), 7u);  // 0.2 s at 30 fps, frame 0 included
}

// The level is the mean pose of the first 30 frames, its spread that of those frames, and every
// row is measured against it: against the truth less its mean over the same frames, the rows
// agree to the vision's own error. A source that ends too soon writes no level at all.
TEST(Cli, VisionCapturesALevelReferenceAveragedOverFrames) {
    const std::string dir = ballplate::testing::scratchPath("ballplate_level");
    std::filesystem::remove_all(dir);
    const std::string scenario = ballplate::testing::scratchPath("level_hold.json");
    std::ofstream(scenario) << R"({"schema_version": 1, "duration_s": 1.2,
        "ball": {"x_m": 0.03, "y_m": -0.02}, "setpoints": [{"t_s": 0, "x_m": 0.03, "y_m": -0.02}]})";
    ASSERT_EQ(runBallplate("render --scenario " + scenario + " --out " + dir).exitCode, 0);
    const std::string level = dir + "/level.yml";
    const Outcome o =
        runBallplate("vision --source " + dir + " --calib " + dir + "/camera.yml --csv " + dir +
                     "/seen.csv --capture-level " + level);
    ASSERT_EQ(o.exitCode, 0) << o.out;
    ASSERT_TRUE(std::filesystem::exists(level));
    std::smatch summary;
    ASSERT_TRUE(std::regex_search(
        o.out, summary,
        std::regex(
            R"re(\{"level_frames": 30, "level_spread_deg": ([0-9.e-]+), "corner_noise_px": ([0-9.e-]+), "pose_fit_limit_px": ([0-9.e-]+)\})re")))
        << o.out;
    const double spreadDeg = std::stod(summary[1]);
    // The still plate's fits are the camera's noise, and later poses are held to four times it
    // (at least 0.6 px).
    std::vector<double> fits;
    for (const auto& row : readCsv(dir + "/seen.csv"))
        if (fits.size() < 30 && row[1] == 1)
            fits.push_back(row[5]);
    ASSERT_EQ(fits.size(), 30u);
    std::nth_element(fits.begin(), fits.begin() + 15, fits.end());  // the upper median
    EXPECT_NEAR(std::stod(summary[2]), fits[15], 1e-6);
    EXPECT_NEAR(std::stod(summary[3]), std::max(0.6, 4 * std::stod(summary[2])), 1e-5);
    std::stringstream file;
    file << std::ifstream(level).rdbuf();
    EXPECT_NE(file.str().find("frames: 30"), std::string::npos) << file.str();
    const auto seen = readCsv(dir + "/seen.csv");
    const auto truth = readCsv(dir + "/truth.csv");
    ASSERT_EQ(seen.size(), 37u);  // 1.2 s at 30 fps, every frame written, those of the capture too
    ASSERT_EQ(truth.size(), seen.size());
    double meanAlpha = 0.0, meanBeta = 0.0, squares = 0.0;
    for (int i = 0; i < 30; ++i) {
        ASSERT_EQ(seen[i][1], 1) << "plate lost in frame " << i;
        meanAlpha += truth[i][2] / 30.0;
        meanBeta += truth[i][3] / 30.0;
        squares += seen[i][2] * seen[i][2] + seen[i][3] * seen[i][3];
    }
    // The balancing plate moves a few tenths of a degree: the spread says so, as the rows do.
    EXPECT_GT(spreadDeg, 0.05);
    EXPECT_NEAR(spreadDeg, std::sqrt(squares / 30.0), 0.05);
    // Each row is off by its own frame's error (on the twin's frames 0.30° at worst,
    // docs/vision.md's accuracy table) plus what is left in a mean of 30 (a few hundredths).
    for (std::size_t i = 0; i < seen.size(); ++i) {
        EXPECT_NEAR(seen[i][2], truth[i][2] - meanAlpha, 0.35) << "alpha, frame " << i;
        EXPECT_NEAR(seen[i][3], truth[i][3] - meanBeta, 0.35) << "beta, frame " << i;
    }
    const std::string unwritten = dir + "/level_of_100.yml";
    const Outcome tooShort =
        runBallplate("vision --source " + dir + " --calib " + dir + "/camera.yml --csv " + dir +
                     "/again.csv --capture-level " + unwritten + " --level-frames 100");
    EXPECT_NE(tooShort.exitCode, 0);
    EXPECT_NE(tooShort.out.find("only 37 of 100 frames showed the board"), std::string::npos)
        << tooShort.out;
    EXPECT_FALSE(std::filesystem::exists(unwritten));
}

// The twin's camera as a source renders the run on the rig of --rig: a rig that may tilt only
// 0.3° barely moves the ball in the same half second. Without --calib the frames are seen with
// the calibration they are rendered with.
TEST(Cli, VisionOnTheTwinsCameraUsesTheRigItIsGiven) {
    const std::string dir = ballplate::testing::scratchPath("ballplate_twin_source");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string scenario = dir + "/half_second.json";
    std::ofstream(scenario) << R"({"schema_version": 1, "duration_s": 0.5,
        "ball": {"x_m": 0.05, "y_m": 0.0}, "setpoints": [{"t_s": 0, "x_m": 0.0, "y_m": 0.0}]})";
    nlohmann::json rig;
    std::ifstream(ballplate::testing::sourcePath("calib/rig.json")) >> rig;
    rig["limits"]["tilt_limit_deg"] = 0.3;
    std::ofstream(dir + "/stiff_rig.json") << rig.dump(2);
    const std::string calib = ballplate::testing::sourcePath("calib/twin_camera.yml");
    auto lastBallXmm = [&](const std::string& options, const std::string& csv) {
        const Outcome o =
            runBallplate("vision --source twin:" + scenario + options + " --csv " + csv);
        EXPECT_EQ(o.exitCode, 0) << o.out;
        const auto rows = readCsv(csv);
        EXPECT_EQ(rows.size(), 16u);
        return rows.empty() ? 0.0 : rows.back()[7];
    };
    EXPECT_LT(lastBallXmm("", dir + "/default.csv"), 45.0);
    EXPECT_GT(
        lastBallXmm(" --calib " + calib + " --rig " + dir + "/stiff_rig.json", dir + "/stiff.csv"),
        48.0);
}

TEST(Cli, VisionOnAMissingSourceFailsNamingIt) {
    const Outcome o =
        runBallplate("vision --source /nonexistent/frames --calib /nonexistent/c.yml");
    EXPECT_NE(o.exitCode, 0);
    EXPECT_NE(o.out.find("/nonexistent/"), std::string::npos) << o.out;
}

}  // namespace
