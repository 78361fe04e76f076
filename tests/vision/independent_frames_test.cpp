// The pipeline on frames it was not tuned on: ray-traced by traced_scene.hpp (not the twin's
// renderer), other lenses and calibrations, cameras 0–30° oblique at 0.4–0.8 m, light, noise,
// blur, and a ball on the board. The figures are printed beside the twin renderer's own
// (plate_pose_test.cpp), so a change that helps one and hurts the other shows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "ballplate/common/units.hpp"
#include "ballplate/twin/twin_params.hpp"
#include "ballplate/vision/ball_detector.hpp"
#include "ballplate/vision/level_reference.hpp"
#include "ballplate/vision/plate_detector.hpp"
#include "ballplate/vision/plate_tracker.hpp"
#include "rendered_scene.hpp"
#include "traced_scene.hpp"

namespace ballplate::vision {
namespace {

using namespace testing_support;

double angleDeg(const cv::Vec3d& a, const cv::Vec3d& b) {
    return radToDeg(std::acos(std::min(1.0, a.dot(b) / cv::norm(a) / cv::norm(b))));
}

struct Figures {
    std::vector<double> normalDeg, ballMm, fitPx, sigmaDeg;
    int frames = 0, plateRefused = 0, ballMissed = 0;
};

Figures measureTracedFrames() {
    const PlateBoard board = plateBoard();
    const Conditions conditions[] = {
        {1.0, 0.0, 2.0, 0.0}, {0.6, 0.3, 3.0, 0.0}, {1.15, -0.2, 2.0, 0.8}, {0.8, 0.1, 4.0, 1.2}};
    const double tilts[][2] = {{0.0, 0.0}, {8.0, -5.0}, {-12.0, 6.0}, {4.0, 10.0}};
    Figures f;
    std::mt19937 random(7);
    std::uniform_real_distribution<double> spot(-0.08, 0.08);
    for (double focal : {800.0, 1100.0, 1400.0}) {
        DivisionLens lens;
        lens.fx = lens.fy = focal;
        lens.cx = 647.0;
        lens.cy = 352.0;
        lens.lambda = focal > 1200 ? -0.05 : -0.10;  // longer lenses bend less
        const CameraCalibration calibration = lens.fittedCalibration();
        const PlateDetector plates(board, calibration);
        BallDetector balls(board, calibration, BallDetectorSettings{});
        for (double distance : {0.4, 0.6, 0.8}) {
            for (double oblique : {0.0, 10.0, 20.0, 30.0}) {
                for (int k = 0; k < 2; ++k) {
                    const int n = f.frames;
                    const Placement where{distance, oblique, 45.0 * (n % 8)};
                    const auto& tilt = tilts[n % 4];
                    const cv::Point2d ball(spot(random), spot(random));
                    TracedTruth truth;
                    const cv::Mat image = traceScene(board, lens, where, tilt[0], tilt[1], ball,
                                                     0.020, conditions[n % 4], n, &truth);
                    ++f.frames;
                    PlateDetector seeker = plates;
                    seeker.setExpectedNormal(levelNormalInCamera(where));
                    const PlateObservation plate = seeker.detect(image);
                    // Judged as the live loop judges a first pose: fit, spread and doubt.
                    if (PlateTracker().update(plate, 0.0).state != TrackedPlate::State::Fresh) {
                        ++f.plateRefused;
                        continue;
                    }
                    f.sigmaDeg.push_back(plate.tiltSigmaDeg);
                    f.normalDeg.push_back(angleDeg(plate.normalInCamera(), truth.normalInCamera));
                    f.fitPx.push_back(plate.reprojectionPx);
                    const BallObservation seen = balls.detect(image, plate);
                    if (!seen.found) {
                        ++f.ballMissed;
                        continue;
                    }
                    f.ballMm.push_back(1000 * std::hypot(seen.plateM.x - truth.ballM.x,
                                                         seen.plateM.y - truth.ballM.y));
                }
            }
        }
    }
    return f;
}

TEST(IndependentFrames, PlateAndBallOnRayTracedFrames) {
    const Figures f = measureTracedFrames();
    ASSERT_FALSE(f.normalDeg.empty());
    ASSERT_FALSE(f.ballMm.empty());
    std::printf(
        "ray-traced frames (not the twin's renderer): %d frames, plate refused %d (%.1f %%), "
        "ball missed %d\n"
        "  plate normal error: median %.3f deg, p95 %.3f deg, worst %.3f deg\n"
        "  corner fit (RMS reprojection): median %.3f px, p95 %.3f px, worst %.3f px\n"
        "  tilt doubt (one sigma): median %.3f deg, p95 %.3f deg, worst %.3f deg\n"
        "  ball error: median %.2f mm, p95 %.2f mm, worst %.2f mm\n",
        f.frames, f.plateRefused, 100.0 * f.plateRefused / f.frames, f.ballMissed,
        percentile(f.normalDeg, 0.5), percentile(f.normalDeg, 0.95), percentile(f.normalDeg, 1.0),
        percentile(f.fitPx, 0.5), percentile(f.fitPx, 0.95), percentile(f.fitPx, 1.0),
        percentile(f.sigmaDeg, 0.5), percentile(f.sigmaDeg, 0.95), percentile(f.sigmaDeg, 1.0),
        percentile(f.ballMm, 0.5), percentile(f.ballMm, 0.95), percentile(f.ballMm, 1.0));
    // The pose issue's targets; the worst normal error is bounded by what the p95 target allows
    // twice over (measured 0.31°).
    EXPECT_LE(percentile(f.normalDeg, 0.5), 0.2);
    EXPECT_LE(percentile(f.normalDeg, 0.95), 0.5);
    EXPECT_LE(percentile(f.normalDeg, 1.0), 1.0);
    EXPECT_LE(f.plateRefused, f.frames / 50);  // at most 2 %
    EXPECT_LE(f.ballMissed, f.frames / 50);
    EXPECT_LE(percentile(f.ballMm, 0.5), 0.5);
    EXPECT_LE(percentile(f.ballMm, 0.95), 1.5);

    // The twin's model sensor stands for this pipeline, so its noise must be no smaller than what
    // the pipeline gets wrong here: the per-axis RMS of the ball error, offsets and jitter alike
    // (measured 0.21 mm; counting an offset as white noise is pessimistic, since the loop passes
    // noise on through its derivative and an offset only once).
    double squaredMm2 = 0.0;  // each error's length squared: both axes' squares
    for (double e : f.ballMm)
        squaredMm2 += e * e;
    const double perAxisRmsM = std::sqrt(squaredMm2 / (2.0 * f.ballMm.size())) / 1000.0;
    std::printf("  ball error per axis: RMS %.3f mm (the model sensor's noise: %.3f mm)\n",
                1000 * perAxisRmsM, 1000 * twin::TwinParams{}.cameraNoiseM);
    EXPECT_GE(twin::TwinParams{}.cameraNoiseM, 0.95 * perAxisRmsM);
}

// A calibration that is not this camera's (a wide lens's distortion left out) makes the board's
// corners fit no pose well, here at about 2 px on a clean frame: the pose is refused with the
// reason. The right calibration fits the same frame at about 0.2 px. (Milder mismatches, up to
// λ = −0.3 at 0.3 m, still fit within 0.8 px and give normals within 0.3°: those are kept.)
// Beyond the rig's range: a camera 1-2 m off, within 5° of face-on (boards 90-300 px across),
// where a tilt shows only through faint perspective. The poses the tracker accepts are never a
// flip of the planar ambiguity, but some are a degree off with little doubt: what docs/vision.md
// reports as the limit of a far camera. Measured, and bounded so that it cannot grow unseen.
TEST(IndependentFrames, AFarCameraNearlyFaceOnGivesNoFlipsAndSaysHowFarOff) {
    const PlateBoard board = plateBoard();
    std::mt19937 random(8);
    std::uniform_real_distribution<double> distance(1.0, 2.0), oblique(0.0, 5.0),
        azimuth(0.0, 360.0), tilt(-10.0, 10.0), focal(800.0, 1400.0);
    int frames = 0, accepted = 0, degreeOff = 0;
    std::vector<double> offDeg;
    for (; frames < 40; ++frames) {
        DivisionLens lens;
        lens.fx = lens.fy = focal(random);
        lens.cx = 640;
        lens.cy = 360;
        const Placement where{distance(random), oblique(random), azimuth(random)};
        const double alphaDeg = tilt(random), betaDeg = tilt(random);
        TracedTruth truth;
        const cv::Mat image = traceScene(board, lens, where, alphaDeg, betaDeg, {0.3, 0.3}, 0.020,
                                         Conditions{}, frames, &truth);
        PlateDetector plates(board, lens.fittedCalibration());
        plates.setExpectedNormal(levelNormalInCamera(where));
        const PlateObservation seen = plates.detect(image);
        if (PlateTracker().update(seen, 0.0).state != TrackedPlate::State::Fresh)
            continue;
        ++accepted;
        offDeg.push_back(angleDeg(seen.normalInCamera(), truth.normalInCamera));
        degreeOff += offDeg.back() > 1.0;
    }
    std::printf(
        "far camera (1-2 m, within 5 deg of face-on): %d frames, %d poses accepted, %d over "
        "1 deg off; normal error median %.2f, worst %.2f deg\n",
        frames, accepted, degreeOff, percentile(offDeg, 0.5), percentile(offDeg, 1.0));
    EXPECT_GE(accepted, frames * 8 / 10);
    EXPECT_LT(percentile(offDeg, 1.0), 2.0);  // no flip (those are 10° and more)
    EXPECT_LE(degreeOff, frames / 5);
}

TEST(IndependentFrames, APoseThatFitsItsCornersBadlyIsRefused) {
    const PlateBoard board = plateBoard();
    DivisionLens lens;
    lens.fx = lens.fy = 800;
    lens.lambda = -0.5;
    const Placement where{0.25, 10.0, 30.0};
    TracedTruth truth;
    const cv::Mat image = traceScene(board, lens, where, 6.0, -4.0, {0.3, 0.3}, 0.020,
                                     {1.0, 0.0, 2.0, 0.0}, 5, &truth);
    const CameraCalibration right = lens.fittedCalibration();
    PlateDetector detector(board, right);
    const PlateObservation good = detector.detect(image);
    ASSERT_TRUE(good.found) << good.reason;
    EXPECT_LT(good.reprojectionPx, 0.5);
    CameraCalibration wrong = right;
    wrong.distortion.assign(wrong.distortion.size(), 0.0);
    PlateDetector misled(board, wrong);
    const PlateObservation refused = misled.detect(image);
    std::printf("the right calibration fits at %.2f px; without its distortion the pose is %s\n",
                good.reprojectionPx, refused.found ? "accepted" : refused.reason.c_str());
    EXPECT_FALSE(refused.found);
    EXPECT_NE(refused.reason.find("px RMS"), std::string::npos) << refused.reason;
    EXPECT_NE(refused.reason.find("calibration"), std::string::npos) << refused.reason;
}

// A still plate seen by a weak camera (800 px focal length, 0.8 m, 20° oblique, noise σ 4): one
// frame's pose can be half a degree off; the mean of 20 is nearer the truth than the typical
// frame, and its spread says how far the frames scattered.
TEST(IndependentFrames, AveragingAStillPlateNarrowsItsLevel) {
    const PlateBoard board = plateBoard();
    DivisionLens lens;
    lens.fx = lens.fy = 800;
    const CameraCalibration calibration = lens.fittedCalibration();
    const Placement where{0.8, 20.0, 30.0};
    PlateDetector detector(board, calibration);
    detector.setExpectedNormal(levelNormalInCamera(where));
    std::vector<PlateObservation> poses;
    std::vector<double> singleDeg;
    cv::Vec3d truthNormal;
    for (int frame = 0; frame < 20; ++frame) {
        TracedTruth truth;
        const cv::Mat image = traceScene(board, lens, where, 0.0, 0.0, {0.3, 0.3}, 0.020,
                                         {1.0, 0.0, 4.0, 0.6}, 1000 + frame, &truth);
        const PlateObservation pose = detector.detect(image);
        ASSERT_TRUE(pose.found) << pose.reason;
        poses.push_back(pose);
        singleDeg.push_back(angleDeg(pose.normalInCamera(), truth.normalInCamera));
        truthNormal = truth.normalInCamera;
    }
    const LevelReference level = LevelReference::average(poses);
    const double meanDeg = angleDeg(level.boardToCamera * cv::Vec3d(0, 0, -1), truthNormal);
    std::printf(
        "still plate, 20 noisy frames: one frame %.3f deg off (median), the mean %.3f deg "
        "off, spread %.3f deg\n",
        percentile(singleDeg, 0.5), meanDeg, level.spreadDeg);
    EXPECT_EQ(level.frames, 20);
    EXPECT_LT(meanDeg, percentile(singleDeg, 0.5));
    // The spread is the scatter about the mean: no larger than the frames' own errors.
    EXPECT_GT(level.spreadDeg, 0.0);
    EXPECT_LE(level.spreadDeg, percentile(singleDeg, 1.0));
}

}  // namespace
}  // namespace ballplate::vision
