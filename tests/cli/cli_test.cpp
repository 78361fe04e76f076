#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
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

namespace {

using ballplate::testing::Outcome;
using ballplate::testing::runBallplate;

nlohmann::json runJson(const std::string& arguments) {
    const Outcome o = runBallplate(arguments);
    EXPECT_EQ(o.exitCode, 0) << o.out;
    return nlohmann::json::parse(o.out);
}

TEST(Cli, IkPrintsServoAnglesAndTheirNormalError) {
    const auto thesis = runJson("ik --alpha 10 --beta 0 --method thesis");
    EXPECT_NEAR(thesis["servo_deg"][0].get<double>(), 40.97, 0.005);
    EXPECT_NEAR(thesis["servo_deg"][1].get<double>(), 25.22, 0.005);
    EXPECT_NEAR(thesis["normal_error_deg"].get<double>(), 0.41, 0.01);
    const auto exact = runJson("ik --alpha 10 --beta 0");
    EXPECT_LT(exact["normal_error_deg"].get<double>(), 1e-6);
    EXPECT_TRUE(exact["reachable"].get<bool>());
    EXPECT_EQ(exact["pulse_us"].size(), 3u);
}

TEST(Cli, IkOfAnUnreachablePoseFailsWithTheReason) {
    const Outcome o = runBallplate("ik --alpha 10 --beta 0 --height 30");
    EXPECT_NE(o.exitCode, 0);
    EXPECT_NE(o.out.find("unreachable"), std::string::npos) << o.out;
}

// (20°, 20°) is 28° from level: past the rig file's 20°, and under a 35° limit past servo 3's
// pulse range. Either way the angles are still given.
TEST(Cli, IkOutsideTheTiltLimitOrTheServoRangeSaysSoButStillAnswers) {
    const auto out = runJson("ik --alpha 20 --beta 20");
    EXPECT_FALSE(out["reachable"].get<bool>());
    EXPECT_TRUE(out["pulse_us"].is_null());
    EXPECT_NE(out["limit"].get<std::string>().find("from level"), std::string::npos);
    EXPECT_EQ(out["servo_deg"].size(), 3u);
    nlohmann::json rig;
    std::ifstream(ballplate::testing::sourcePath("calib/rig.json")) >> rig;
    rig["limits"]["tilt_limit_deg"] = 35.0;
    const std::string wide = ::testing::TempDir() + "wide_limit_rig.json";
    std::ofstream(wide) << rig.dump(2);
    const auto servo = runJson("ik --alpha 20 --beta 20 --rig " + wide);
    EXPECT_FALSE(servo["reachable"].get<bool>());
    EXPECT_NE(servo["limit"].get<std::string>().find("servo 3"), std::string::npos);
}

TEST(Cli, FkInvertsIk) {
    const auto ik = runJson("ik --alpha 7 --beta -4");
    const auto& s = ik["servo_deg"];
    const auto fk =
        runJson("fk --servo " + std::to_string(s[0].get<double>()) + " " +
                std::to_string(s[1].get<double>()) + " " + std::to_string(s[2].get<double>()));
    EXPECT_NEAR(fk["alpha_deg"].get<double>(), 7.0, 1e-4);
    EXPECT_NEAR(fk["beta_deg"].get<double>(), -4.0, 1e-4);
    EXPECT_NEAR(fk["height_cm"].get<double>(), 10.0, 1e-4);
    for (const char* key : {"x_cm", "y_cm", "yaw_deg"})
        EXPECT_TRUE(fk.contains(key));
}

TEST(Cli, SimPrintsTheMetricsAndWritesTheCsv) {
    const std::string csv = ::testing::TempDir() + "step.csv";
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
    const std::string dir = ::testing::TempDir();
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
    double plannedWorst = 0.0, plainWorst = 0.0;
    for (int seed = 7; seed <= 18; ++seed) {
        const std::string common =
            " --twin " + file + " --gains-file " + gainsFile + " --seed " + std::to_string(seed);
        plannedWorst = std::max(
            plannedWorst, runJson("sim --scenario step" + common)["settling_s"].get<double>());
        plainWorst =
            std::max(plainWorst,
                     runJson("sim --scenario " + plainStep + common)["settling_s"].get<double>());
    }
    EXPECT_NEAR(plannedWorst, t["measured"]["step_settling_s"].get<double>(), 1e-9);
    EXPECT_NEAR(plainWorst, t["measured"]["plain_step_settling_s"].get<double>(), 1e-9);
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
    const Outcome refused = runBallplate("tune --settle 0.3 --out " + dir + "never.json");
    EXPECT_EQ(refused.exitCode, 3) << refused.out;
    EXPECT_NE(refused.out.find("cannot settle a 10 cm step in 0.3 s"), std::string::npos)
        << refused.out;
    EXPECT_NE(refused.out.find("nothing written"), std::string::npos) << refused.out;
    EXPECT_FALSE(std::ifstream(dir + "never.json").good());
    const Outcome missing = runBallplate("tune --twin /nowhere/twin.json");
    EXPECT_NE(missing.exitCode, 0);
    EXPECT_NE(missing.out.find("/nowhere/twin.json"), std::string::npos) << missing.out;
}

TEST(Cli, SimReportsEachTargetOfASequence) {
    const std::string file = ::testing::TempDir() + "sequence.json";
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

TEST(Cli, BadArgumentsFailWithAMessage) {
    for (const char* args : {"ik --alpha ten --beta 0", "ik --alpha 1", "sim", "frobnicate",
                             "sim --scenario step --gains 1 2", "sim --scenario nowhere",
                             "sim --scenario step --gains -1 0 0", "fk --servo 1 2 3 --rig /nope",
                             "live --setpoints 99999", "live --setpoints nowhere:9871"}) {
        const Outcome o = runBallplate(args);
        EXPECT_NE(o.exitCode, 0) << args;
        EXPECT_NE(o.out.find("ballplate"), std::string::npos) << args << ": " << o.out;
    }
}

// --log-level, anywhere on the line, echoes the session's events to stderr; the commands that
// reach a rig keep the session log in the user's state folder (`paths` names it), and a level
// that is not one is refused with the ones there are.
TEST(Cli, TheLogLevelEchoesEventsAndRigCommandsKeepASessionLog) {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "ballplate_state_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    const std::filesystem::path state = pattern;
    const std::string env = "XDG_STATE_HOME=" + state.string();
    const Outcome flashed = runBallplate("flash --port /nonexistent/ttyBP0 --log-level info", env);
    EXPECT_NE(flashed.exitCode, 0) << flashed.out;
    EXPECT_NE(flashed.out.find(" error flash: /nonexistent/ttyBP0: flashing "), std::string::npos)
        << flashed.out;
    const std::filesystem::path logs = state / "ballplate" / "logs";
    std::vector<std::filesystem::path> sessions;
    for (const auto& entry : std::filesystem::directory_iterator(logs))
        sessions.push_back(entry.path());
    ASSERT_EQ(sessions.size(), 1u);
    std::ifstream in(sessions.front());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find(" info session: ballplate "), std::string::npos) << text;
    EXPECT_NE(text.find("started (flash)"), std::string::npos) << text;
    EXPECT_NE(text.find(" error flash: /nonexistent/ttyBP0: flashing "), std::string::npos) << text;

    const Outcome quiet = runBallplate("flash --port /nonexistent/ttyBP0", env);
    EXPECT_EQ(quiet.out.find(" error flash: "), std::string::npos)
        << "echoed unasked: " << quiet.out;
    const Outcome paths = runBallplate("paths", env);
    EXPECT_NE(paths.out.find(logs.string()), std::string::npos) << paths.out;
    const Outcome bad = runBallplate("--log-level loud ik --alpha 1 --beta 0");
    EXPECT_EQ(bad.exitCode, 64) << bad.out;
    EXPECT_NE(bad.out.find("debug, info, warning, error or off"), std::string::npos) << bad.out;
    std::filesystem::remove_all(state);
}

// Whole numbers stay whole: a fraction is refused naming the option, never truncated, and a
// firmware setting out of range is refused before any port is opened.
TEST(Cli, FractionsWhereWholeNumbersBelongAreRefused) {
    const struct {
        const char* args;
        const char* named;
    } cases[] = {
        {"flash --port /nonexistent --attempts 2.5", "--attempts: '2.5' is not a whole number"},
        {"flash --port /nonexistent --baud 115200.7", "--baud: '115200.7' is not a whole number"},
        {"link --port /nonexistent settings wdt=1e300", "wdt: 1e300 is out of range"},
        {"link --port /nonexistent settings wdt=250.5", "wdt: '250.5' is not a whole number"},
    };
    for (const auto& c : cases) {
        const Outcome o = runBallplate(c.args);
        EXPECT_NE(o.exitCode, 0) << c.args;
        EXPECT_NE(o.out.find(c.named), std::string::npos) << c.args << ": " << o.out;
    }
}

// Numbers are decimal and in range; files are regular, sane in size and nesting, and every
// refusal names the file and, where there is one, the field.
TEST(Cli, BadInputIsRefusedNamingWhatIsWrong) {
    namespace fs = std::filesystem;
    const fs::path dir = ballplate::testing::scratchFolder("ballplate_bad_input");
    fs::create_directories(dir / "text_png");
    fs::create_directories(dir / "huge_png");
    auto write = [&](const fs::path& path, const std::string& text) {
        std::ofstream(path, std::ios::binary) << text;
        return path.string();
    };
    const std::string overflow =
        write(dir / "overflow.json", R"({"schema_version": 1, "name": "x", "duration_s": 1e309})");
    const std::string tinyStep = write(
        dir / "step.json",
        R"({"schema_version": 1, "name": "x", "duration_s": 8, "twin": {"physics_step_s": 1e-12}})");
    const std::string deep =
        write(dir / "deep.json", std::string(100000, '[') + std::string(100000, ']'));
    const std::string big = write(dir / "big.json", "[" + std::string(2 << 20, ' ') + "]");
    write(dir / "text_png" / "a.png", "not an image at all");
    // A PNG whose header claims 60000 × 60000 pixels (its chunks' CRCs right, so only the
    // size is wrong).
    auto chunk = [](const std::string& type, const std::string& data) {
        const std::string body = type + data;
        std::uint32_t crc = 0xFFFFFFFFu;
        for (unsigned char byte : body) {
            crc ^= byte;
            for (int k = 0; k < 8; ++k)
                crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
        crc = ~crc;
        std::string out;
        for (std::uint32_t v : {static_cast<std::uint32_t>(data.size()), crc}) {
            std::string word;
            for (int shift = 24; shift >= 0; shift -= 8)
                word += static_cast<char>((v >> shift) & 0xFF);
            out += out.empty() ? word + body : word;
        }
        return out;
    };
    const std::string png =
        std::string("\x89PNG\r\n\x1a\n", 8) +
        chunk("IHDR", std::string("\0\0\xea\x60\0\0\xea\x60\x08\x02\0\0\0", 13)) +
        chunk("IDAT", std::string("\x78\x9c\x03\0\0\0\0\x01", 8)) + chunk("IEND", "");
    write(dir / "huge_png" / "a.png", png);
    const std::string calib = std::string(BALLPLATE_SOURCE_DIR) + "/calib/twin_camera.yml";
    const struct {
        std::string args;
        int exitCode;
        std::string says;
    } cases[] = {
        {"ik --alpha 0x10 --beta 0", 64, "not a decimal number"},
        {"ik --alpha nan --beta 0", 64, "not a decimal number"},
        {"ik --alpha 5 --beta 0 --height -5", 64, "--height: -5 is out of range"},
        {"ik --alpha 95 --beta 0", 64, "--alpha: 95 is out of range"},
        {"fk --servo 1e300 0 0", 64, "--servo: 1e300 is out of range"},
        {"sim --scenario step --rig /dev/zero", 65, "/dev/zero: not a regular file"},
        {"sim --scenario step --rig /tmp", 65, "/tmp: not a regular file"},
        {"sim --scenario step --rig " + big, 65, "too large for a settings file"},
        {"sim --scenario " + overflow, 65, "duration_s: number too large"},
        {"sim --scenario " + tinyStep, 65, "physics_step_s must be in"},
        {"sim --scenario " + deep, 65, "nested more than 32 levels"},
        {"vision --source " + (dir / "text_png").string() + " --calib " + calib, 65,
         "a.png: not a readable image"},
        {"vision --source " + (dir / "huge_png").string() + " --calib " + calib, 65,
         "a.png: not a readable image (its header claims an image too large"},
    };
    for (const auto& c : cases) {
        const Outcome o = runBallplate(c.args);
        EXPECT_EQ(o.exitCode, c.exitCode) << c.args << ": " << o.out;
        EXPECT_NE(o.out.find(c.says), std::string::npos) << c.args << ": " << o.out;
    }
    fs::remove_all(dir);
}

TEST(Cli, EveryCommandHasHelp) {
    for (const char* command :
         {"--help", "ik --help", "fk --help", "sim --help", "board --help", "vision --help",
          "render --help", "link --help", "gui --help", "live --help", "ports --help",
          "flash --help", "paths --help", "tune --help"}) {
        const Outcome o = runBallplate(command);
        EXPECT_EQ(o.exitCode, 0) << command;
        EXPECT_NE(o.out.find("usage"), std::string::npos) << command;
    }
}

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
    const std::string dir = ::testing::TempDir() + "ballplate_rendered";
    std::filesystem::remove_all(dir);  // no frames of an earlier run may be read
    const std::string scenario = ::testing::TempDir() + "short_push.json";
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
    const std::string dir = ::testing::TempDir() + "ballplate_reasons_" + std::to_string(getpid());
    std::filesystem::remove_all(dir);
    const std::string scenario = ::testing::TempDir() + "reasons.json";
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
        ASSERT_EQ(rows[i].size(), 12u) << "row " << i;
        if (i == 5 || i == 7)
            continue;
        EXPECT_EQ(rows[i][1], "1") << "row " << i;
        EXPECT_EQ(rows[i][9], "corners") << "row " << i;
        EXPECT_EQ(rows[i][10], rows[i][4]) << "all the corners seen are used, row " << i;
        EXPECT_EQ(rows[i][11], "") << "row " << i;
    }
    EXPECT_EQ(rows[5][1], "0");
    EXPECT_EQ(rows[5][9], "held");
    EXPECT_EQ(rows[5][10], "0");
    EXPECT_EQ(rows[5][11], "the plate cannot turn that fast");
    EXPECT_EQ(rows[7][9], "held");
    EXPECT_NE(rows[7][11], "");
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
    const std::string dir = ::testing::TempDir() + "ballplate_mismatch_" + std::to_string(getpid());
    std::filesystem::remove_all(dir);
    const std::string scenario = ::testing::TempDir() + "mismatch.json";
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

// --version names this build and the firmware it ships, as the project's own files say them.
TEST(Cli, VersionNamesTheBuildAndItsFirmware) {
    std::stringstream cmake, codes;
    cmake << std::ifstream(ballplate::testing::sourcePath("CMakeLists.txt")).rdbuf();
    codes << std::ifstream(ballplate::testing::sourcePath("firmware/ballplate_firmware/bp_codes.h"))
                 .rdbuf();
    std::smatch project, firmware;
    const std::string cmakeText = cmake.str(), codesText = codes.str();
    ASSERT_TRUE(std::regex_search(cmakeText, project,
                                  std::regex(R"re(project\(ballplate VERSION ([0-9.]+))re")));
    ASSERT_TRUE(
        std::regex_search(codesText, firmware, std::regex(R"re(BP_FIRMWARE_VERSION "([^"]+)")re")));
    for (const char* spelling : {"--version", "version"}) {
        const Outcome o = runBallplate(spelling);
        EXPECT_EQ(o.exitCode, 0) << o.out;
        EXPECT_EQ(o.out,
                  "ballplate " + project[1].str() + " (firmware " + firmware[1].str() + ")\n");
    }
}

// A recording the window made names its camera in the info beside it: `vision` then needs no
// --calib and sees what it sees with --calib; without that info it asks for one.
TEST(Cli, VisionTakesARecordingsOwnCalibrationFromItsInfo) {
    const std::string dir = ::testing::TempDir() + "ballplate_recorded_" + std::to_string(getpid());
    std::filesystem::remove_all(dir);
    const std::string scenario = ::testing::TempDir() + "recorded.json";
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
    const std::string dir = ::testing::TempDir() + "ballplate_csv_out";
    std::filesystem::remove_all(dir);
    const std::string scenario = ::testing::TempDir() + "csv_out.json";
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
    const std::string dir = ::testing::TempDir() + "ballplate_level";
    std::filesystem::remove_all(dir);
    const std::string scenario = ::testing::TempDir() + "level_hold.json";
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
// 0.3° barely moves the ball in the same half second.
TEST(Cli, VisionOnTheTwinsCameraUsesTheRigItIsGiven) {
    const std::string dir = ::testing::TempDir() + "ballplate_twin_source";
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
    auto lastBallXmm = [&](const std::string& rigOption, const std::string& csv) {
        const Outcome o = runBallplate("vision --source twin:" + scenario + " --calib " + calib +
                                       rigOption + " --csv " + csv);
        EXPECT_EQ(o.exitCode, 0) << o.out;
        const auto rows = readCsv(csv);
        EXPECT_EQ(rows.size(), 16u);
        return rows.empty() ? 0.0 : rows.back()[7];
    };
    EXPECT_LT(lastBallXmm("", dir + "/default.csv"), 45.0);
    EXPECT_GT(lastBallXmm(" --rig " + dir + "/stiff_rig.json", dir + "/stiff.csv"), 48.0);
}

TEST(Cli, VisionOnAMissingSourceFailsNamingIt) {
    const Outcome o =
        runBallplate("vision --source /nonexistent/frames --calib /nonexistent/c.yml");
    EXPECT_NE(o.exitCode, 0);
    EXPECT_NE(o.out.find("/nonexistent/"), std::string::npos) << o.out;
}

// Without a display (whatever the machine running the tests has), no command is the headless
// demo: the scenarios, then the live pipeline through rendered frames holding the ball.
// Without a display the window cannot open: say so and exit normally (Qt itself would abort).
TEST(Cli, GuiWithoutADisplayFailsWithAMessage) {
    const Outcome o = runBallplate("gui", "env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM");
    EXPECT_EQ(o.exitCode, 69) << o.out;
    EXPECT_NE(o.out.find("no display"), std::string::npos) << o.out;
    // A DISPLAY naming an X server that is not there counts as none.
    const Outcome gone =
        runBallplate("gui", "env -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM DISPLAY=:93");
    EXPECT_EQ(gone.exitCode, 69) << gone.out;
}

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

namespace ballplate::testing {
namespace {

TEST(Cli, CommissionFindsATwinsTrimsWritesTheRigFileAndSimRunsTheIdentifiedTwin) {
    const std::string dir = ::testing::TempDir() + "commission_cli";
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
    const std::string dir = ::testing::TempDir() + "commission_cli_unplugged";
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
