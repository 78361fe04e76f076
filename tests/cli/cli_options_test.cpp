#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../run_ballplate.hpp"
#include "../test_paths.hpp"

// What every command shares: help, version, the log level, and refusing bad input.
namespace {

using ballplate::testing::Outcome;
using ballplate::testing::runBallplate;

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

}  // namespace
