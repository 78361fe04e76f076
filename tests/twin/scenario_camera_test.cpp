// The twin's rendered camera running a scenario, read like any other frame source.
#include "ballplate/twin/scenario_camera.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "../test_paths.hpp"
#include "../vision/rendered_scene.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/vision/ball_detector.hpp"
#include "ballplate/vision/plate_detector.hpp"

namespace ballplate::twin {
namespace {

using namespace vision::testing_support;

// The ball's x on the plate in the first and last frames the camera saw.
std::pair<double, double> firstAndLastBallX(const config::RigConfig& rig, int* frames) {
    const std::string file = ballplate::testing::scratchPath("scenario_camera.json");
    std::ofstream(file) << R"({"schema_version": 1, "duration_s": 0.5,
        "ball": {"x_m": 0.05, "y_m": 0.0}, "setpoints": [{"t_s": 0, "x_m": 0.0, "y_m": 0.0}]})";
    ScenarioCamera camera(rig, resolveScenario(file), twinCamera(), plateBoard());
    EXPECT_EQ(camera.obtainedSize(), cv::Size(1280, 720));
    EXPECT_DOUBLE_EQ(camera.obtainedFps(), 30.0);
    const vision::PlateBoard board = plateBoard();
    const vision::PlateDetector plates(board, twinCamera());
    const vision::BallDetector balls(board, twinCamera(), vision::BallDetectorSettings{});
    cv::Mat frame;
    double firstX = 0.0, lastX = 0.0;
    *frames = 0;
    while (camera.next(&frame)) {
        const vision::BallObservation ball = balls.detect(frame, plates.detect(frame));
        EXPECT_TRUE(ball.found) << "frame " << *frames;
        if (*frames == 0)
            firstX = ball.plateM.x;
        lastX = ball.plateM.x;
        ++*frames;
    }
    return {firstX, lastX};
}

TEST(ScenarioCamera, SeesTheRunOnTheRigItWasGiven) {
    EXPECT_THROW(resolveScenario("no-such-scenario"), config::ConfigError);
    const config::RigConfig rig =
        config::loadRigConfig(ballplate::testing::sourcePath("calib/rig.json"));
    int frames = 0;
    const auto [firstX, lastX] = firstAndLastBallX(rig, &frames);
    EXPECT_EQ(frames, 16);  // 0.5 s at 30 fps, frame 0 included
    EXPECT_NEAR(firstX, 0.05, 0.0015);
    EXPECT_LT(lastX, 0.045);  // the controller is already bringing it in
    // A rig whose plate may tilt only 0.3°: the same controller barely moves the ball, so the
    // frames come from the rig passed in, not from a file of its own choosing.
    config::RigConfig stiff = rig;
    stiff.tiltLimitRad = degToRad(0.3);
    const auto [stiffFirstX, stiffLastX] = firstAndLastBallX(stiff, &frames);
    EXPECT_NEAR(stiffFirstX, 0.05, 0.0015);
    EXPECT_GT(stiffLastX, 0.048);
}

}  // namespace
}  // namespace ballplate::twin
