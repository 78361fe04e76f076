#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "../test_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/vision/camera_calibration.hpp"
#include "ballplate/vision/level_reference.hpp"
#include "rendered_scene.hpp"

namespace ballplate::vision {
namespace {

using namespace testing_support;

// A camera 8° off vertical: what it sees is not the plate's tilt until a level reference says
// what level looks like.
twin::CameraPose leaningCamera() {
    twin::CameraPose pose = twin::CameraPose::lookingDown(0.5, 0.10);
    const cv::Matx33d lean(1, 0, 0, 0, std::cos(0.14), -std::sin(0.14), 0, std::sin(0.14),
                           std::cos(0.14));
    const cv::Vec3d position = -(pose.rotation.t() * pose.translation);
    pose.rotation = lean * pose.rotation;
    pose.translation = -(pose.rotation * position);
    return pose;
}

TEST(LevelReference, TiltIsMeasuredAgainstTheCapturedLevelNotTheCamera) {
    const PlateBoard board = plateBoard();
    const twin::CameraRenderer renderer(twinCamera(), leaningCamera(), board);
    const PlateDetector detector(board, twinCamera());
    const PlateObservation level = detector.detect(renderer.render({0, 0, 0, 0, 0, 0.10}));
    ASSERT_TRUE(level.found);
    const LevelReference reference = LevelReference::capture(level);
    EXPECT_NEAR(radToDeg(reference.tiltOf(level).alphaRad), 0.0, 1e-9);

    const kinematics::PlatePose tilted{degToRad(6.0), degToRad(-4.0), degToRad(0.5), 0, 0, 0.10};
    const PlateObservation seen = detector.detect(renderer.render(tilted));
    ASSERT_TRUE(seen.found);
    const kinematics::Tilt tilt = reference.tiltOf(seen);
    // Two single frames, the level and the tilted one, each off by up to the twin's frames' p95
    // (0.18°, plate_pose_test.cpp): their difference about √2 times that (measured 0.26°).
    EXPECT_NEAR(radToDeg(tilt.alphaRad), 6.0, 0.3);
    EXPECT_NEAR(radToDeg(tilt.betaRad), -4.0, 0.3);
    // Read naively as if the camera looked straight down, α would be the lean's 8° off.
    const cv::Vec3d n = seen.normalInCamera();
    const kinematics::Tilt naive = kinematics::tiltFromNormal({n[0], -n[1], -n[2]});
    EXPECT_GT(std::abs(radToDeg(naive.alphaRad) - 6.0), 5.0);
}

TEST(LevelReference, SurvivesASaveAndLoad) {
    LevelReference reference;
    reference.boardToCamera = cv::Matx33d(1, 0, 0, 0, 0, -1, 0, 1, 0);
    reference.date = "2026-12-12";
    reference.frames = 30;
    reference.spreadDeg = 0.042;
    const std::string path = ballplate::testing::scratchPath("level.yml");
    saveLevelReference(path, reference);
    const LevelReference back = loadLevelReference(path);
    EXPECT_LT(cv::norm(back.boardToCamera - reference.boardToCamera), 1e-12);
    EXPECT_EQ(back.date, "2026-12-12");
    EXPECT_EQ(back.frames, 30);
    EXPECT_DOUBLE_EQ(back.spreadDeg, 0.042);
    // A file from before frames and spread were kept reads as one frame.
    std::ofstream(path)
        << "%YAML:1.0\n---\nboard_to_camera: !!opencv-matrix\n   rows: 3\n"
           "   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n";
    EXPECT_EQ(loadLevelReference(path).frames, 1);
    EXPECT_EQ(loadLevelReference(path).spreadDeg, 0.0);
}

TEST(LevelReference, AFileThatIsNoRotationIsRefused) {
    const std::string path = ballplate::testing::scratchPath("bad_level.yml");
    std::ofstream(path)
        << "%YAML:1.0\n---\nboard_to_camera: !!opencv-matrix\n   rows: 3\n   cols: 3\n"
           "   dt: d\n   data: [ 2., 0., 0., 0., 1., 0., 0., 0., 1. ]\n";
    try {
        loadLevelReference(path);
        FAIL();
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("not a rotation"), std::string::npos) << e.what();
    }
}

// The message loading `text` as a level reference fails with ("" if it loads).
std::string levelRefusal(const std::string& name, const std::string& text) {
    const std::string path = ballplate::testing::scratchPath(name);
    std::ofstream(path) << text;
    try {
        loadLevelReference(path);
        return "";
    } catch (const config::ConfigError& e) {
        return e.what();
    }
}

TEST(LevelReference, NotANumberOrInfinityIsRefused) {
    const std::string head =
        "%YAML:1.0\n---\nboard_to_camera: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n";
    EXPECT_NE(
        levelRefusal("nan_level.yml", head + "   data: [ .nan, 0., 0., 0., 1., 0., 0., 0., 1. ]\n")
            .find("not a finite number"),
        std::string::npos);
    EXPECT_NE(
        levelRefusal("inf_level.yml", head + "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., .inf ]\n")
            .find("not a finite number"),
        std::string::npos);
    EXPECT_NE(
        levelRefusal("inf_spread.yml", head + "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
                                              "spread_deg: .inf\n")
            .find("spread_deg"),
        std::string::npos);
    EXPECT_EQ(
        levelRefusal("good_level.yml", head + "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"),
        "");
}

// A YAML nested thousands of levels deep overflowed OpenCV's recursive parser (SIGSEGV): it is
// refused before parsing, in flow and in block style.
TEST(LevelReference, ADeeplyNestedFileIsRefusedNotACrash) {
    std::string flow = "%YAML:1.0\n---\nboard_to_camera: ";
    for (int i = 0; i < 100000; ++i)
        flow += "[";
    EXPECT_NE(levelRefusal("deep_flow.yml", flow + "\n").find("nested deeper"), std::string::npos);
    std::string block = "%YAML:1.0\n---\n";
    for (int i = 0; i < 1000; ++i)  // 0.5 MB: under the size limit, so the depth is what refuses it
        block += std::string(static_cast<std::size_t>(i), ' ') + "a" + std::to_string(i) + ":\n";
    EXPECT_NE(levelRefusal("deep_block.yml", block).find("nested deeper"), std::string::npos);
}

// A FIFO given as a calibration or level file is refused at once; opening it would block.
TEST(LevelReference, AFifoIsRefusedWithoutWaiting) {
    const std::string path = ballplate::testing::scratchPath("level_fifo");
    ::unlink(path.c_str());
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    for (auto load : {+[](const std::string& p) { (void)loadLevelReference(p); },
                      +[](const std::string& p) { (void)loadCameraCalibration(p); }}) {
        try {
            load(path);
            ADD_FAILURE() << "a FIFO was read";
        } catch (const config::ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos)
                << e.what();
        }
    }
    ::unlink(path.c_str());
}

}  // namespace
}  // namespace ballplate::vision
