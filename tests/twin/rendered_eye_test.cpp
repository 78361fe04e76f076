// The rendered sensor: the twin's frames, with a camera's sensor noise, through the real vision.
#include "ballplate/twin/rendered_eye.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../test_paths.hpp"
#include "../vision/rendered_scene.hpp"
#include "ballplate/config/rig_config.hpp"

namespace ballplate::twin {
namespace {

using namespace vision::testing_support;

struct Looks {
    std::vector<double> xM;
    double worstErrorM = 0.0;
};

// 20 frames at 30 fps of a ball at rest on the level plate, seen by an eye with that noise.
Looks lookAtAStillBall(double imageNoiseLevels, std::uint64_t seed) {
    const auto rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));
    DigitalTwin twin(rig, TwinParams{});
    const BallState still{0.03, -0.02, 0.0, 0.0};
    RenderedEye eye(plateBoard(), twinCamera(), rig.geometry.neutralHeightM, rig.ballRadiusM,
                    imageNoiseLevels, seed);
    Looks looks;
    for (int frame = 0; frame < 20; ++frame) {
        twin.advanceTo(frame / 30.0);
        twin.setBall(still);  // held where it is (the neutral plate is not quite level)
        const control::BallMeasurement m = eye.look(twin);
        EXPECT_TRUE(m.seen) << "frame " << frame;
        looks.xM.push_back(m.xM);
        looks.worstErrorM =
            std::max(looks.worstErrorM, std::hypot(m.xM - twin.ball().xM, m.yM - twin.ball().yM));
    }
    return looks;
}

double spreadM(const std::vector<double>& values) {
    double mean = 0.0;
    for (double v : values)
        mean += v / values.size();
    double sum = 0.0;
    for (double v : values)
        sum += (v - mean) * (v - mean);
    return std::sqrt(sum / values.size());
}

// Without sensor noise every frame of a still scene measures the same; with the twin's default
// 2 levels the ball's outline moves a little from frame to frame, as on a real sensor (measured:
// 0.023 mm), far less than the ball's size and the same for the same seed.
TEST(RenderedEye, SensorNoiseScattersTheBallByAFractionOfAPixelAndRepeatsPerSeed) {
    const Looks clean = lookAtAStillBall(0.0, 1);
    EXPECT_LT(spreadM(clean.xM), 1e-6);  // the plate's pose still settles by nanometres
    const Looks noisy = lookAtAStillBall(TwinParams{}.cameraImageNoiseLevels, 1);
    std::printf("a still ball's x over 20 frames: spread %.4f mm clean, %.4f mm with noise\n",
                1000 * spreadM(clean.xM), 1000 * spreadM(noisy.xM));
    EXPECT_GT(spreadM(noisy.xM), 5e-6);
    EXPECT_LT(spreadM(noisy.xM), 2e-4);  // under half a pixel of this camera (2.4 px/mm)
    EXPECT_LT(noisy.worstErrorM, 1e-3);
    EXPECT_EQ(lookAtAStillBall(TwinParams{}.cameraImageNoiseLevels, 1).xM, noisy.xM);
    EXPECT_NE(lookAtAStillBall(TwinParams{}.cameraImageNoiseLevels, 2).xM, noisy.xM);
}

}  // namespace
}  // namespace ballplate::twin
