#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <opencv2/imgproc.hpp>

#include "../test_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/vision/ball_detector.hpp"
#include "ballplate/vision/frame_source.hpp"
#include "ballplate/vision/top_view.hpp"
#include "rendered_scene.hpp"

namespace ballplate::vision {
namespace {

using namespace testing_support;

// The display's top view: 600 × 600 at 2 px/mm, centre in the middle, +y up, undistorted.
TEST(TopView, ShowsTheBallWhereThePlateHasIt) {
    const twin::CameraRenderer renderer = twinRenderer();
    const PlateBoard board = plateBoard();
    const PlateDetector detector(board, renderer.camera());
    const kinematics::PlatePose tilted{degToRad(8), degToRad(-6), 0, 0, 0, 0.10};
    const cv::Point2d ball(0.06, 0.04);
    const cv::Mat image = renderer.render(tilted, ball, 0.02);
    const cv::Mat top = renderTopView(image, detector.detect(image), board, renderer.camera());
    ASSERT_EQ(top.size(), cv::Size(600, 600));
    // The ball's footprint: orange pixels around where its contact point maps (it stands 2 cm
    // above the plate, so it shows a little outward of the contact point, as seen from above).
    cv::Mat hsv, mask;
    cv::cvtColor(top, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(0, 120, 30), cv::Scalar(25, 255, 255), mask);
    const cv::Moments m = cv::moments(mask, true);
    ASSERT_GT(m.m00, 500);
    const cv::Point2d centroid(m.m10 / m.m00, m.m01 / m.m00);
    const cv::Point2d expected = topViewPixel(ball);
    EXPECT_NEAR(centroid.x, expected.x, 12.0);
    EXPECT_NEAR(centroid.y, expected.y, 12.0);
    EXPECT_GT(centroid.x, 300);  // +x right
    EXPECT_LT(centroid.y, 300);  // +y up
}

// The display interpolates the lens mapping between grid nodes 10 px apart; against projecting
// every pixel exactly, the picture may differ only by interpolation noise.
TEST(TopView, InterpolatedLensMappingMatchesTheExactOne) {
    const twin::CameraRenderer renderer = twinRenderer();
    const PlateBoard board = plateBoard();
    const PlateDetector detector(board, renderer.camera());
    const cv::Mat image =
        renderer.render({degToRad(12), degToRad(9), 0, 0, 0, 0.10}, {0.05, -0.07}, 0.02);
    const PlateObservation plate = detector.detect(image);
    ASSERT_TRUE(plate.found);
    const cv::Mat top = renderTopView(image, plate, board, renderer.camera());
    std::vector<cv::Point3f> points;
    for (int v = 0; v < kTopViewSidePx; ++v) {
        for (int u = 0; u < kTopViewSidePx; ++u) {
            const cv::Point2d p = topViewToPlate({u + 0.5, v + 0.5});
            points.emplace_back(static_cast<float>(p.x + board.plateCentreInBoardM.x),
                                static_cast<float>(board.plateCentreInBoardM.y - p.y), 0.0f);
        }
    }
    std::vector<cv::Point2f> pixels;
    const auto& camera = renderer.camera();
    cv::projectPoints(points, plate.rvec, plate.tvec, cv::Mat(camera.cameraMatrix),
                      cv::Mat(camera.distortion), pixels);
    cv::Mat mapX(kTopViewSidePx, kTopViewSidePx, CV_32F),
        mapY(kTopViewSidePx, kTopViewSidePx, CV_32F);
    for (int i = 0; i < kTopViewSidePx * kTopViewSidePx; ++i) {
        mapX.at<float>(i / kTopViewSidePx, i % kTopViewSidePx) = pixels[i].x;
        mapY.at<float>(i / kTopViewSidePx, i % kTopViewSidePx) = pixels[i].y;
    }
    cv::Mat exact;
    cv::remap(image, exact, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    cv::Mat difference;
    cv::absdiff(top, exact, difference);
    const double meanLevels = cv::mean(difference)[0];
    std::printf("top view: mean difference %.3f levels\n", meanLevels);
    EXPECT_LT(meanLevels, 1.0);
}

TEST(TopView, PixelsAndPlatePointsRoundTrip) {
    const cv::Point2d p(0.0312, -0.0877);
    EXPECT_LT(cv::norm(topViewToPlate(topViewPixel(p)) - p), 1e-12);
    EXPECT_LT(cv::norm(topViewPixel({0, 0}) - cv::Point2d(300, 300)), 1e-12);
}

TEST(FrameSource, AMissingCameraIsAClearError) {
    try {
        FrameSource source("camera:57");
        FAIL() << "a camera 57 opened";
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot open camera 57"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW(FrameSource("camera:x"), config::ConfigError);
    EXPECT_THROW(FrameSource("/nonexistent/video.avi"), config::ConfigError);
}

// A folder of stills from another tool: TIFF and .jpeg as well as PNG, JPEG and BMP, matched in
// any case, read in name order; anything else is left alone, and an empty folder says what is
// read.
TEST(FrameSource, AFolderReadsEveryImageKindInNameOrder) {
    namespace fs = std::filesystem;
    const fs::path dir = fs::path(ballplate::testing::scratchPath("ballplate_stills"));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::vector<std::pair<std::string, int>> stills = {
        {"a.TIF", 10}, {"b.jpeg", 20}, {"c.tiff", 30}, {"d.png", 40}, {"e.Jpg", 50}, {"f.bmp", 60}};
    for (const auto& [name, width] : stills)
        ASSERT_TRUE(cv::imwrite((dir / name).string(),
                                cv::Mat(16, width, CV_8UC3, cv::Scalar(0, 128, 255))))
            << name;
    std::ofstream(dir / "notes.txt") << "not an image";
    FrameSource source(dir.string());
    cv::Mat frame;
    for (const auto& [name, width] : stills) {
        ASSERT_TRUE(source.next(&frame)) << name;
        EXPECT_EQ(frame.cols, width) << name;
    }
    EXPECT_FALSE(source.next(&frame));
    fs::remove_all(dir);
    fs::create_directories(dir);
    try {
        FrameSource empty(dir.string());
        FAIL() << "an empty folder opened";
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(".png, .jpg, .jpeg, .bmp, .tif, .tiff"),
                  std::string::npos)
            << e.what();
    }
    fs::remove_all(dir);
}

TEST(Lighting, TheBallIsFoundWhateverSideTheLightComesFrom) {
    twin::CameraRenderer renderer = twinRenderer();
    const PlateBoard board = plateBoard();
    const PlateDetector plates(board, renderer.camera());
    const BallDetector balls(board, renderer.camera(), BallDetectorSettings{});
    const cv::Point2d ball(-0.04, 0.05);
    for (const cv::Vec3d& light :
         {cv::Vec3d(0, 0, 1), cv::Vec3d(1, 0, 0.3), cv::Vec3d(-0.7, -0.7, 0.4)}) {
        renderer.setLight(light);
        const cv::Mat image = renderer.render({0, 0, 0, 0, 0, 0.10}, ball, 0.02);
        const BallObservation seen = balls.detect(image, plates.detect(image));
        ASSERT_TRUE(seen.found) << seen.reason;
        EXPECT_LT(1000 * cv::norm(seen.plateM - ball), 1.5) << light;
    }
}

}  // namespace
}  // namespace ballplate::vision
