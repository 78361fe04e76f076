#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "ballplate/common/units.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/vision/ball_detector.hpp"
#include "rendered_scene.hpp"

namespace ballplate::vision {
namespace {

constexpr double kBallRadiusM = 0.020;

using namespace testing_support;

class Ball : public ::testing::Test {
  protected:
    PlateBoard board = plateBoard();
    twin::CameraRenderer renderer = twinRenderer();
    CameraCalibration camera = renderer.camera();
    PlateDetector plates{board, camera};
    BallDetector balls{board, camera, BallDetectorSettings{}};

    double normalErrorDeg(const kinematics::PlatePose& truth, const PlateObservation& seen) {
        return testing_support::normalErrorDeg(renderer, truth, seen);
    }
};

// The vision issue's accuracy bounds with the ball hiding markers: plate normal median ≤ 0.2°,
// p95 ≤ 0.5°; ball position median ≤ 0.5 mm, p95 ≤ 1.5 mm.
TEST_F(Ball, PlateAndBallAccuracyOverTiltsAndPositions) {
    std::vector<double> normalDeg, ballMm;
    int hidingMarkers = 0;
    for (double a : {-15.0, 0.0, 15.0}) {
        for (double b : {-15.0, 0.0, 15.0}) {
            for (double yaw : {-2.0, 2.0}) {
                for (const cv::Point2d ball :
                     {cv::Point2d(0, 0), cv::Point2d(0.05, 0.03), cv::Point2d(-0.07, -0.05),
                      cv::Point2d(0.10, -0.08), cv::Point2d(-0.03, 0.11)}) {
                    const kinematics::PlatePose truth{degToRad(a), degToRad(b), degToRad(yaw),
                                                      0.002,       -0.003,      0.10};
                    const cv::Mat image = renderer.render(truth, ball, kBallRadiusM);
                    const PlateObservation plate = plates.detect(image);
                    ASSERT_TRUE(plate.found) << plate.reason;
                    if (plate.markers < 12)
                        ++hidingMarkers;
                    normalDeg.push_back(normalErrorDeg(truth, plate));
                    const BallObservation seen = balls.detect(image, plate);
                    ASSERT_TRUE(seen.found) << seen.reason;
                    ballMm.push_back(1000 * cv::norm(seen.plateM - ball));
                }
            }
        }
    }
    std::printf(
        "%zu frames (%d with markers hidden by the ball): normal median %.3f p95 %.3f deg; "
        "ball median %.2f p95 %.2f max %.2f mm\n",
        ballMm.size(), hidingMarkers, percentile(normalDeg, 0.5), percentile(normalDeg, 0.95),
        percentile(ballMm, 0.5), percentile(ballMm, 0.95), percentile(ballMm, 1.0));
    EXPECT_GT(hidingMarkers, 20);
    EXPECT_LE(percentile(normalDeg, 0.5), 0.2);
    EXPECT_LE(percentile(normalDeg, 0.95), 0.5);
    EXPECT_LE(percentile(ballMm, 0.5), 0.5);
    EXPECT_LE(percentile(ballMm, 0.95), 1.5);
}

// A sphere off the lens's axis images as an ellipse whose centre lies outward of the ray through
// the sphere's centre (f·ρ²·tan θ/cos² θ: 1.2 px for a 2 cm ball half a metre away 30° off axis,
// f 1000 px); the detector places the ball by that ray. The outline here is traced on its own,
// by ray-sphere tests along 720 directions, so only the geometry is shared.
TEST_F(Ball, TheRayThroughTheSpheresCentreIsFoundFromItsOutline) {
    CameraCalibration pinhole;
    pinhole.cameraMatrix = cv::Matx33d(1000, 0, 640, 0, 1000, 360, 0, 0, 1);
    pinhole.imageSize = {1280, 720};
    const BallDetector detector(board, pinhole, BallDetectorSettings{});
    const double radiusM = 0.02, distanceM = 0.5;
    for (double offAxisDeg : {0.0, 10.0, 20.0, 30.0}) {
        for (double azimuthDeg : {0.0, 135.0, 250.0}) {
            const double theta = degToRad(offAxisDeg), phi = degToRad(azimuthDeg);
            const cv::Vec3d centre =
                distanceM * cv::Vec3d(std::sin(theta) * std::cos(phi),
                                      std::sin(theta) * std::sin(phi), std::cos(theta));
            auto hits = [&](const cv::Point2d& px) {
                cv::Vec3d ray((px.x - 640) / 1000, (px.y - 360) / 1000, 1.0);
                ray /= cv::norm(ray);
                return cv::norm(centre - centre.dot(ray) * ray) < radiusM;
            };
            const cv::Point2d projectedPx(640 + 1000 * centre[0] / centre[2],
                                          360 + 1000 * centre[1] / centre[2]);
            std::vector<cv::Point2f> outline;
            for (int k = 0; k < 720; ++k) {
                const cv::Point2d along(std::cos(k * kPi / 360), std::sin(k * kPi / 360));
                double inside = 0.0, outside = 200.0;
                while (outside - inside > 1e-4) {
                    const double mid = 0.5 * (inside + outside);
                    (hits(projectedPx + mid * along) ? inside : outside) = mid;
                }
                const cv::Point2d edge = projectedPx + inside * along;
                outline.emplace_back(static_cast<float>(edge.x), static_cast<float>(edge.y));
            }
            cv::Point2f outlineCentre;
            float outlineRadius = 0;
            cv::minEnclosingCircle(outline, outlineCentre, outlineRadius);
            const cv::Point2d truth(centre[0] / centre[2], centre[1] / centre[2]);
            const cv::Point2d ray = detector.sphereCentreRay(outlineCentre, outlineRadius);
            const double errorPx = 1000 * cv::norm(ray - truth);
            const double outlineErrorPx = cv::norm(cv::Point2d(outlineCentre) - projectedPx);
            EXPECT_LT(errorPx, 0.02) << offAxisDeg << " deg off axis";
            if (offAxisDeg >= 20.0) {
                EXPECT_GT(outlineErrorPx, 0.5) << offAxisDeg << " deg off axis";
            }
        }
    }
}

// The old pipeline mapped the ball's centre as if it lay on the plate: off by millimetres.
TEST_F(Ball, IgnoringTheBallsHeightWouldBeMillimetresOff) {
    const kinematics::PlatePose level{0, 0, 0, 0, 0, 0.10};
    const cv::Point2d ball(0.10, 0.06);
    const cv::Mat image = renderer.render(level, ball, kBallRadiusM);
    const PlateObservation plate = plates.detect(image);
    const BallObservation seen = balls.detect(image, plate);
    ASSERT_TRUE(seen.found);
    const double corrected = 1000 * cv::norm(seen.plateM - ball);
    const double naive =
        1000 * cv::norm(balls.pixelToPlate(seen.imageCentre, plate, 0.0).value() - ball);
    EXPECT_LT(corrected, 0.5);
    EXPECT_GT(naive, 3.0);  // r·(offset/height) = 20 mm × 117 mm / 500 mm ≈ 4.7 mm
}

TEST_F(Ball, NoBallIsReported) {
    const cv::Mat image = renderer.render({0, 0, 0, 0, 0, 0.10});
    const BallObservation seen = balls.detect(image, plates.detect(image));
    EXPECT_FALSE(seen.found);
    EXPECT_EQ(seen.reason, "no ball-coloured blob");
}

// The operator's click on the ball picks a window that finds it as well as the shipped one;
// a click on the white plate or off the image picks nothing.
TEST_F(Ball, AClickOnTheBallPicksAWorkingColourWindow) {
    const kinematics::PlatePose level{0, 0, degToRad(4), 0, 0, 0.10};
    const cv::Mat image = renderer.render(level, {-0.05, 0.06}, kBallRadiusM);
    const PlateObservation plate = plates.detect(image);
    const BallObservation shipped = balls.detect(image, plate);
    ASSERT_TRUE(shipped.found);
    const auto picked = hsvRangeAround(image, cv::Point(shipped.imageCentre), 4);
    ASSERT_TRUE(picked.has_value());
    EXPECT_TRUE(picked->validate().empty()) << picked->validate();
    BallDetectorSettings settings;
    settings.hsv = *picked;
    const BallObservation seen = BallDetector(board, camera, settings).detect(image, plate);
    ASSERT_TRUE(seen.found) << seen.reason;
    EXPECT_LT(1000 * cv::norm(seen.plateM - shipped.plateM), 0.3);

    EXPECT_FALSE(hsvRangeAround(image, {40, 40}, 4).has_value());
    EXPECT_FALSE(hsvRangeAround(image, {-5, 10}, 4).has_value());
}

TEST_F(Ball, AnOrangeBlobOfTheWrongSizeIsIgnored) {
    const kinematics::PlatePose level{0, 0, 0, 0, 0, 0.10};
    cv::Mat image = renderer.render(level, {0.04, -0.03}, kBallRadiusM);
    cv::circle(image, {300, 120}, 120, cv::Scalar(20, 110, 255),
               cv::FILLED);  // a large orange thing
    const PlateObservation plate = plates.detect(image);
    const BallObservation seen = balls.detect(image, plate);
    ASSERT_TRUE(seen.found);
    EXPECT_LT(1000 * cv::norm(seen.plateM - cv::Point2d(0.04, -0.03)), 0.5);
}

TEST_F(Ball, TheCandidateNearestThePredictionWins) {
    const kinematics::PlatePose level{0, 0, 0, 0, 0, 0.10};
    cv::Mat image = renderer.render(level, {0.04, -0.03}, kBallRadiusM);
    // A second ball-sized orange disc, larger than the ball, elsewhere on the plate.
    cv::circle(image, {500, 250}, 52, cv::Scalar(20, 110, 255), cv::FILLED);
    const PlateObservation plate = plates.detect(image);
    const BallObservation unguided = balls.detect(image, plate);
    const BallObservation guided = balls.detect(image, plate, cv::Point2d(688, 392));
    ASSERT_TRUE(guided.found);
    EXPECT_GT(cv::norm(unguided.plateM - cv::Point2d(0.04, -0.03)), 0.01);  // the larger one
    EXPECT_LT(1000 * cv::norm(guided.plateM - cv::Point2d(0.04, -0.03)), 0.5);
}

// Robustness: exposure changes, sensor noise and motion blur must not lose plate or ball.
TEST_F(Ball, DarkOverExposedNoisyAndBlurredFramesStillWork) {
    const kinematics::PlatePose truth{degToRad(6), degToRad(-8), 0.0, 0.0, 0.0, 0.10};
    const cv::Point2d ball(0.05, -0.04);
    const cv::Mat clean = renderer.render(truth, ball, kBallRadiusM);
    struct Case {
        const char* name;
        twin::ExposureOptions options;
    };
    const Case cases[] = {{"dark", {0.35, 2.0, 0.0, 1}},
                          {"over-exposed", {1.8, 2.0, 0.0, 2}},
                          {"noisy", {1.0, 6.0, 0.0, 3}},
                          {"motion blur", {1.0, 2.0, 4.0, 4}}};
    for (const auto& c : cases) {
        const cv::Mat image = twin::expose(clean, c.options);
        const PlateObservation plate = plates.detect(image);
        ASSERT_TRUE(plate.found) << c.name << ": " << plate.reason;
        EXPECT_LT(normalErrorDeg(truth, plate), 0.5) << c.name;
        const BallObservation seen = balls.detect(image, plate);
        ASSERT_TRUE(seen.found) << c.name << ": " << seen.reason;
        EXPECT_LT(1000 * cv::norm(seen.plateM - ball), 1.5) << c.name;
    }
}

TEST_F(Ball, ABallAtThePlatesEdgeIsFound) {
    const kinematics::PlatePose truth{degToRad(-5), degToRad(7), 0.0, 0.0, 0.0, 0.10};
    const cv::Point2d edge(0.0, -0.135);  // its contact point 15 mm inside the rim
    const cv::Mat image = renderer.render(truth, edge, kBallRadiusM);
    const PlateObservation plate = plates.detect(image);
    ASSERT_TRUE(plate.found);
    const BallObservation seen = balls.detect(image, plate);
    ASSERT_TRUE(seen.found) << seen.reason;
    EXPECT_LT(1000 * cv::norm(seen.plateM - edge), 1.5);
}

TEST(Exposure, IsDeterministicPerSeedAndClips) {
    const cv::Mat grey(10, 10, CV_8UC3, cv::Scalar(200, 200, 200));
    const cv::Mat a = twin::expose(grey, {1.0, 5.0, 0.0, 7});
    const cv::Mat b = twin::expose(grey, {1.0, 5.0, 0.0, 7});
    const cv::Mat c = twin::expose(grey, {1.0, 5.0, 0.0, 8});
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
    EXPECT_EQ(twin::expose(grey, {2.0, 0.0, 0.0, 1}).at<cv::Vec3b>(0, 0)[0], 255);
}

TEST_F(Ball, TheWindowAroundThePredictionGivesTheSameBallAndFallsBack) {
    const kinematics::PlatePose level{0, 0, 0, 0, 0, 0.10};
    const cv::Mat image = renderer.render(level, {0.03, 0.02}, kBallRadiusM);
    const PlateObservation plate = plates.detect(image);
    const BallObservation full = balls.detect(image, plate);
    ASSERT_TRUE(full.found);
    const BallObservation windowed =
        balls.detect(image, plate, full.imageCentre + cv::Point2d(15, -10));
    ASSERT_TRUE(windowed.found);
    EXPECT_LT(cv::norm(windowed.plateM - full.plateM), 1e-6);
    const BallObservation fallback =
        balls.detect(image, plate, cv::Point2d(50, 50));  // wrong guess
    ASSERT_TRUE(fallback.found);
    EXPECT_LT(cv::norm(fallback.plateM - full.plateM), 1e-6);
}

TEST_F(Ball, SettingsAreValidated) {
    BallDetectorSettings s;
    s.hsv.hueMax = 200;
    EXPECT_NE(s.validate(), "");
    s = {};
    s.minRadiusPx = 50;
    s.maxRadiusPx = 10;
    EXPECT_NE(s.validate(), "");
    HsvRange red{170, 10, 100, 255, 100, 255};  // wraps through 0
    EXPECT_EQ(red.validate(), "");
}

// With no prediction the largest candidate wins, but only on the plate: a bigger orange thing
// beside the rig (here a disc drawn off the plate's edge) must lose to the ball on the plate.
TEST_F(Ball, ABlobOffThePlateIsNotTheBall) {
    const kinematics::PlatePose level{0, 0, 0, 0, 0, 0.10};
    const cv::Point2d ball(0.04, 0.02);
    cv::Mat image = renderer.render(level, ball, kBallRadiusM);
    const PlateObservation plate = plates.detect(image);
    ASSERT_TRUE(plate.found);
    // 1100 px × 0.15 m / 0.5 m ≈ 330 px from the centre is the rim; 420 px is well off it.
    const cv::Point centre(640 + 420, 360);
    cv::circle(image, centre, 70, cv::Scalar(0, 110, 255), cv::FILLED);
    const BallObservation seen = balls.detect(image, plate);
    ASSERT_TRUE(seen.found) << seen.reason;
    EXPECT_LT(1000 * cv::norm(seen.plateM - ball), 1.5);
    // Alone, the blob off the plate is refused and said to be so.
    cv::Mat onlyBlob = renderer.render(level);
    cv::circle(onlyBlob, centre, 70, cv::Scalar(0, 110, 255), cv::FILLED);
    const BallObservation none = balls.detect(onlyBlob, plates.detect(onlyBlob));
    EXPECT_FALSE(none.found);
    EXPECT_EQ(none.reason, "no ball-coloured blob on the plate");
}

// A prediction that puts the ball at the edge of the search window: the part inside the window
// is not taken for the ball (its centre would be off); the whole frame is searched again.
TEST_F(Ball, ABallClippedByTheSearchWindowIsSearchedAgain) {
    const kinematics::PlatePose level{0, 0, 0, 0, 0, 0.10};
    const cv::Point2d ball(-0.05, 0.03);
    const cv::Mat image = renderer.render(level, ball, kBallRadiusM);
    const PlateObservation plate = plates.detect(image);
    ASSERT_TRUE(plate.found);
    const BallObservation whole = balls.detect(image, plate);
    ASSERT_TRUE(whole.found);
    const int window = BallDetectorSettings{}.searchWindowPx;
    // The window's right edge runs through the ball, a third of its radius from its centre.
    const cv::Point2d predicted(whole.imageCentre.x - window + whole.radiusPx / 3.0,
                                whole.imageCentre.y);
    const BallObservation seen = balls.detect(image, plate, predicted);
    ASSERT_TRUE(seen.found);
    EXPECT_LT(cv::norm(seen.imageCentre - whole.imageCentre), 0.5);
    EXPECT_LT(1000 * cv::norm(seen.plateM - ball), 1.5);
}

}  // namespace
}  // namespace ballplate::vision
