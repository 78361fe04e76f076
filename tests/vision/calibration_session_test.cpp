#include <gtest/gtest.h>

#include "ballplate/common/units.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/vision/calibration_session.hpp"
#include "rendered_scene.hpp"

namespace ballplate::vision {
namespace {

using namespace testing_support;

class Calibration : public ::testing::Test {
  protected:
    PlateBoard board = plateBoard();
    twin::CameraRenderer renderer = twinRenderer();
    CameraCalibration truth = renderer.camera();

    // The board held at a tilt, turned and off-centre, nearer or farther from the camera.
    cv::Mat view(double alphaDeg, double betaDeg, double yawDeg, double xM, double yM,
                 double heightM) {
        return renderer.render(
            {degToRad(alphaDeg), degToRad(betaDeg), degToRad(yawDeg), xM, yM, heightM});
    }
};

// The vision issue's criterion: on rendered views with known intrinsics the session recovers
// fx, fy, cx, cy within 0.5 % and reports an RMS under 0.5 px.
TEST_F(Calibration, RecoversKnownIntrinsicsFromRenderedViews) {
    CalibrationSession session(board, truth.imageSize);
    const double poses[][6] = {{0, 0, 0, 0, 0, 0.10},
                               {30, 0, 10, 0.05, 0.02, 0.12},
                               {-30, 0, -15, -0.05, 0.0, 0.08},
                               {0, 30, 20, 0.0, 0.05, 0.15},
                               {0, -30, 35, 0.02, -0.05, 0.05},
                               {25, 25, 5, 0.08, 0.06, 0.10},
                               {-25, 25, 45, -0.08, 0.06, 0.14},
                               {25, -25, -30, 0.08, -0.06, 0.06},
                               {-25, -25, 60, -0.08, -0.06, 0.12},
                               {15, -10, 80, 0.10, 0.0, 0.18},
                               {-15, 10, -60, -0.10, 0.0, 0.04},
                               {35, 10, 15, 0.0, 0.09, 0.10},
                               {-10, -35, -45, 0.0, -0.09, 0.16},
                               {10, 15, 90, 0.04, 0.04, 0.02}};
    int kept = 0;
    for (const auto& p : poses) {
        kept += session.add(view(p[0], p[1], p[2], p[3], p[4], p[5])) == CaptureVerdict::Kept;
    }
    ASSERT_GE(kept, 12);
    const auto result = session.calibrate();
    ASSERT_TRUE(result.has_value());
    std::printf("fx %.2f fy %.2f cx %.2f cy %.2f k1 %.4f rms %.3f px from %d views\n",
                result->cameraMatrix(0, 0), result->cameraMatrix(1, 1), result->cameraMatrix(0, 2),
                result->cameraMatrix(1, 2), result->distortion[0],
                result->reprojectionErrorPx.value_or(-1), kept);
    EXPECT_NEAR(result->cameraMatrix(0, 0), 1100, 0.005 * 1100);
    EXPECT_NEAR(result->cameraMatrix(1, 1), 1100, 0.005 * 1100);
    EXPECT_NEAR(result->cameraMatrix(0, 2), 639.5, 0.005 * 639.5);
    EXPECT_NEAR(result->cameraMatrix(1, 2), 359.5, 0.005 * 359.5);
    EXPECT_LT(result->reprojectionErrorPx.value_or(1.0), 0.5);
    EXPECT_EQ(result->imageSize, truth.imageSize);
    EXPECT_FALSE(result->date.empty());
    // Every view has its own error, and the worst can be dropped.
    const auto worst = session.worstView();
    ASSERT_TRUE(worst.has_value());
    const double worstError = session.views()[*worst].errorPx;
    for (const auto& v : session.views())
        EXPECT_LE(v.errorPx, worstError);
    session.removeView(*worst);
    EXPECT_EQ(static_cast<int>(session.views().size()), kept - 1);
    EXPECT_FALSE(session.worstView().has_value());  // errors are stale until the next calibrate
}

TEST_F(Calibration, TheSameViewTwiceIsTooSimilar) {
    CalibrationSession session(board, truth.imageSize);
    const cv::Mat frame = view(10, 5, 0, 0, 0, 0.10);
    EXPECT_EQ(session.add(frame), CaptureVerdict::Kept);
    EXPECT_EQ(session.add(frame), CaptureVerdict::TooSimilar);
    EXPECT_EQ(session.views().size(), 1u);
}

TEST_F(Calibration, AutomaticCaptureWaitsForAStillBoard) {
    CalibrationSession session(board, truth.imageSize);
    // Moving: shifted 1 cm (about 22 px) every frame, it is never captured. (A small tilt from
    // straight above hardly moves the corners in the image: that would count as still.)
    for (int k = 0; k < 6; ++k) {
        EXPECT_EQ(session.offer(view(10, 0, 0, 0.01 * k, 0, 0.10)), CaptureVerdict::NotStill) << k;
    }
    EXPECT_TRUE(session.views().empty());
    // Held still: kept on the third identical frame.
    const cv::Mat still = view(20, -10, 15, 0.03, 0.0, 0.10);
    EXPECT_EQ(session.offer(still), CaptureVerdict::NotStill);
    EXPECT_EQ(session.offer(still), CaptureVerdict::NotStill);
    EXPECT_EQ(session.offer(still), CaptureVerdict::Kept);
    EXPECT_EQ(session.offer(still), CaptureVerdict::NotStill);  // counting starts again
}

TEST_F(Calibration, ViewsBeyondTheTiltLimitAreRefused) {
    CaptureRules rules;
    rules.maxTiltDeg = 20.0;
    CalibrationSession session(board, truth.imageSize, rules);
    EXPECT_EQ(session.add(view(32, 0, 0, 0, 0, 0.10)), CaptureVerdict::TooTilted);
    EXPECT_EQ(session.add(view(10, 0, 0, 0, 0, 0.10)), CaptureVerdict::Kept);
}

TEST_F(Calibration, NoBoardAndTooFewViewsAreReported) {
    CalibrationSession session(board, truth.imageSize);
    cv::Mat dark = view(0, 0, 0, 0, 0, 0.10);
    dark.setTo(cv::Scalar(30, 30, 30));
    EXPECT_EQ(session.add(dark), CaptureVerdict::NoBoard);
    EXPECT_FALSE(session.calibrate().has_value());
}

TEST_F(Calibration, CoverageCountsWhereCornersWereSeen) {
    CalibrationSession session(board, truth.imageSize);
    session.add(view(0, 0, 0, 0, 0, 0.10));
    const cv::Mat grid = session.coverage();
    EXPECT_EQ(cv::sum(grid)[0], static_cast<double>(session.views()[0].corners.size()));
    EXPECT_EQ(grid.at<int>(0, 0), 0);  // nothing yet in the image's corner
}

}  // namespace
}  // namespace ballplate::vision
