#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "ballplate/common/units.hpp"
#include "ballplate/twin/camera_renderer.hpp"
#include "ballplate/vision/ball_detector.hpp"
#include "ballplate/vision/frame_tracker.hpp"
#include "ballplate/vision/plate_detector.hpp"
#include "ballplate/vision/plate_tracker.hpp"
#include "grain.hpp"
#include "rendered_scene.hpp"

namespace ballplate::vision {
namespace {

using namespace testing_support;

class PlatePose : public ::testing::Test {
  protected:
    PlateBoard board = plateBoard();
    twin::CameraRenderer renderer = twinRenderer();
    PlateDetector detector{board, renderer.camera()};

    double normalErrorDeg(const kinematics::PlatePose& truth, const PlateObservation& seen) {
        return testing_support::normalErrorDeg(renderer, truth, seen);
    }
};

// The vision issue's plate-normal bounds (median ≤ 0.2°, p95 ≤ 0.5°) on rendered frames over
// tilts of ±15° and parasitic yaws. (No ball in these frames yet: see the vision issue's note.)
TEST_F(PlatePose, NormalFromRenderedFramesIsWithinTheIssuesBounds) {
    std::vector<double> errors, fitsPx;
    for (double a : {-15.0, -7.5, 0.0, 7.5, 15.0}) {
        for (double b : {-15.0, -7.5, 0.0, 7.5, 15.0}) {
            for (double yaw : {-2.0, 2.0}) {
                const kinematics::PlatePose truth{degToRad(a), degToRad(b), degToRad(yaw),
                                                  0.002,       -0.003,      0.10};
                const PlateObservation seen = detector.detect(renderer.render(truth));
                ASSERT_TRUE(seen.found) << a << " " << b << ": " << seen.reason;
                EXPECT_EQ(seen.markers, 12);
                EXPECT_LT(seen.reprojectionPx, 1.0)
                    << a << " " << b << " " << yaw << " corners " << seen.corners;
                errors.push_back(normalErrorDeg(truth, seen));
                fitsPx.push_back(seen.reprojectionPx);
            }
        }
    }
    std::printf(
        "plate normal error over %zu frames: median %.3f deg, p95 %.3f deg, max %.3f deg\n"
        "  corner fit (RMS reprojection): median %.3f px, p95 %.3f px, worst %.3f px\n",
        errors.size(), percentile(errors, 0.5), percentile(errors, 0.95), percentile(errors, 1.0),
        percentile(fitsPx, 0.5), percentile(fitsPx, 0.95), percentile(fitsPx, 1.0));
    EXPECT_LE(percentile(errors, 0.5), 0.2);
    EXPECT_LE(percentile(errors, 0.95), 0.5);
}

// A pose's tilt doubt covers what the corners' noise does to its normal: over noisy copies of a
// frame (a board 1.4 m off, grey noise σ 12), the normals scatter, at their widest, by no more
// than the doubt each pose reports. The doubt is larger (measured 0.55° against 0.24°) since it
// counts each corner's whole misfit, the bias the renderer's far, blurred corners carry in every
// copy as well as the noise; four times the scatter would be a doubt that no longer follows it.
TEST_F(PlatePose, TheTiltsDoubtCoversTheScatterOfItsNormalUnderNoise) {
    const twin::CameraRenderer far(renderer.camera(), twin::CameraPose::lookingDown(1.4, 0.10),
                                   board);
    const kinematics::PlatePose truth{degToRad(5), degToRad(-4), 0.0, 0.0, 0.0, 0.10};
    const cv::Mat clean = far.render(truth);
    cv::RNG noise(17);
    std::vector<cv::Vec3d> normals;
    std::vector<double> doubtsDeg;
    for (int draw = 0; draw < 40; ++draw) {
        const PlateObservation seen = detector.detect(withGrain(clean, 12, noise));
        ASSERT_TRUE(seen.found) << seen.reason;
        normals.push_back(seen.normalInCamera());
        doubtsDeg.push_back(seen.tiltSigmaDeg);
    }
    cv::Vec3d mean(0, 0, 0);
    for (const auto& n : normals)
        mean += n;
    mean /= cv::norm(mean);
    // The scatter in the plane across the mean normal, along its widest direction.
    const cv::Vec3d u = cv::normalize(mean.cross(cv::Vec3d(1, 0, 0))), v = mean.cross(u);
    cv::Matx22d scatter = cv::Matx22d::zeros();
    for (const auto& n : normals) {
        const cv::Vec2d d(n.dot(u), n.dot(v));
        scatter += d * d.t() * (1.0 / normals.size());
    }
    cv::Mat eigenvalues;
    cv::eigen(cv::Mat(scatter), eigenvalues);
    const double widestDeg = radToDeg(std::sqrt(eigenvalues.at<double>(0)));
    const double doubtDeg = percentile(doubtsDeg, 0.5);
    std::printf(
        "board 1.4 m off, noise 12: normals scatter %.3f deg at their widest, doubt %.3f deg "
        "(median of 40)\n",
        widestDeg, doubtDeg);
    EXPECT_GE(doubtDeg, widestDeg);
    EXPECT_LE(doubtDeg, 4.0 * widestDeg);
}

TEST_F(PlatePose, TheFastPathIsAsAccurateAndFallsBack) {
    const kinematics::PlatePose truth{degToRad(7), degToRad(-9), 0.0, 0.0, 0.0, 0.10};
    const cv::Mat image = renderer.render(truth);
    const PlateObservation full = detector.detect(image);
    ASSERT_TRUE(full.found);
    const PlateObservation fast = detector.detect(image, full);
    ASSERT_TRUE(fast.found);
    EXPECT_LT(normalErrorDeg(truth, fast), 0.2);
    // A previous pose far off (the plate was moved by hand): the full frame finds it anyway.
    PlateObservation stale = full;
    stale.tvec += cv::Vec3d(0.3, 0.2, 0.0);
    const PlateObservation recovered = detector.detect(image, stale);
    ASSERT_TRUE(recovered.found);
    EXPECT_LT(normalErrorDeg(truth, recovered), 0.5);
}

// The fast path as the loop uses it: each frame tracked from the previous pose, over a plate
// turning at 90°/s with a ball rolling over it; the same bounds as full detection.
TEST_F(PlatePose, TrackingAMovingPlateStaysWithinTheIssuesBounds) {
    std::vector<double> errors;
    PlateObservation previous;
    for (int k = 0; k < 60; ++k) {
        const double t = k / 30.0;
        const kinematics::PlatePose truth{degToRad(12 * std::sin(2.4 * t)),
                                          degToRad(10 * std::cos(1.7 * t)),
                                          0.0,
                                          0.0,
                                          0.0,
                                          0.10};
        const cv::Mat image =
            renderer.render(truth, {-0.09 + 0.09 * t, 0.04 * std::sin(3 * t)}, 0.02);
        previous = previous.found ? detector.detect(image, previous) : detector.detect(image);
        ASSERT_TRUE(previous.found) << "frame " << k;
        errors.push_back(normalErrorDeg(truth, previous));
    }
    std::printf("tracked over %zu frames: median %.3f deg, p95 %.3f deg, max %.3f deg\n",
                errors.size(), percentile(errors, 0.5), percentile(errors, 0.95),
                percentile(errors, 1.0));
    EXPECT_LE(percentile(errors, 0.5), 0.2);
    EXPECT_LE(percentile(errors, 0.95), 0.5);
}

// The board held up in front of the camera (30° tilted, turned, nearer) is taken away and the
// level plate is seen again. Where the old pose puts the corners there is blank plate: the
// tracker must not confirm its own prediction there (sub-pixel refinement of a blank patch
// leaves a corner in place, and the pose fits itself), but find the plate anew.
TEST_F(PlatePose, TrackingDoesNotConfirmAPoseWhereThereIsNoBoard) {
    const kinematics::PlatePose held{0.0, degToRad(30), degToRad(20), 0.0, 0.05, 0.15};
    PlateObservation previous = detector.detect(renderer.render(held));
    ASSERT_TRUE(previous.found);
    previous = detector.detect(renderer.render(held), previous);  // tracked, as the loop does
    ASSERT_TRUE(previous.found);
    const kinematics::PlatePose level{0.0, 0.0, 0.0, 0.0, 0.0, 0.10};
    const PlateObservation seen =
        detector.detect(renderer.render(level, {0.03, -0.02}, 0.02), previous);
    ASSERT_TRUE(seen.found);
    EXPECT_LT(normalErrorDeg(level, seen), 0.3);
}

TEST_F(PlatePose, HalfTheBoardCoveredGivesAMarkerPoseHeldToTheCamerasFit) {
    const kinematics::PlatePose truth{degToRad(5), degToRad(-4), 0.0, 0.0, 0.0, 0.10};
    cv::Mat image = renderer.render(truth);
    cv::rectangle(image, cv::Rect(0, 0, 640, 720), cv::Scalar(200, 120, 40), cv::FILLED);  // a hand
    // The markers' own corners fit about 1.2 px: on the twin's exact camera (0.6 px allowed)
    // that pose is refused, saying so; a camera whose corners scatter by 0.5 px allows 2 px.
    const PlateObservation strict = detector.detect(image);
    EXPECT_FALSE(strict.found);
    EXPECT_NE(strict.reason.find("the markers' pose fits at"), std::string::npos) << strict.reason;
    CameraCalibration noisy = renderer.camera();
    noisy.reprojectionErrorPx = 0.5;
    const PlateObservation seen = PlateDetector(board, noisy).detect(image);
    ASSERT_TRUE(seen.found) << seen.reason << " markers " << seen.markers;
    EXPECT_LT(seen.markers, 12);
    EXPECT_TRUE(seen.fromMarkers);  // the visible ChArUco corners are collinear here
    // RMS of each marker corner's distance to its reprojection, as for the ChArUco corners
    // (OpenCV's own figure divides by √2 more: per coordinate).
    EXPECT_LT(seen.reprojectionPx, 1.5);
    // Half the board is a 9 cm patch seen from 0.5 m: its tilt shows only weakly in the
    // perspective (3.7° measured), so a marker-only pose is flagged and must not be trusted
    // for tilt; the full board gives the 0.2° above.
    EXPECT_LT(normalErrorDeg(truth, seen), 5.0);
}

// A small patch of board seen face-on fits two poses almost equally (the planar ambiguity:
// mirror images about the line of sight). Told the orientation to expect (the last pose, or
// the level reference), the detector keeps the one nearer it.
// A planar target small in the image fits two poses almost equally: mirror images about the
// line of sight. Seen from 2.5 m by a camera 30° off the vertical, the fit alone takes the
// wrong one for some tilts (the normal off by tens of degrees); told the orientation to expect
// (the level reference, or the last pose), the detector keeps the one nearer it.
TEST_F(PlatePose, ThePlanarAmbiguityIsResolvedByTheExpectedOrientation) {
    const double distanceM = 2.5, lean = degToRad(30.0);
    twin::CameraPose oblique = twin::CameraPose::lookingDown(distanceM, 0.10);
    const cv::Matx33d tilt(1, 0, 0, 0, std::cos(lean), -std::sin(lean), 0, std::sin(lean),
                           std::cos(lean));
    oblique.rotation = tilt * oblique.rotation;
    oblique.translation = cv::Vec3d(0, 0, distanceM) - oblique.rotation * cv::Vec3d(0, 0, 0.10);
    const twin::CameraRenderer far(renderer.camera(), oblique, board);
    const Eigen::Vector3d up = kinematics::PlatePose{}.normal();
    const cv::Vec3d levelNormal = oblique.rotation * cv::Vec3d(up.x(), up.y(), up.z());
    std::vector<double> plainDeg, toldDeg;
    for (double a : {-6.0, 0.0, 6.0}) {
        for (double b : {-6.0, 0.0, 6.0}) {
            const kinematics::PlatePose truth{degToRad(a), degToRad(b), 0.0, 0.0, 0.0, 0.10};
            const cv::Mat image = far.render(truth);
            const PlateObservation guessed = PlateDetector(board, renderer.camera()).detect(image);
            PlateDetector told{board, renderer.camera()};
            told.setExpectedNormal(levelNormal);
            const PlateObservation chosen = told.detect(image);
            ASSERT_TRUE(guessed.found && chosen.found) << a << " " << b;
            plainDeg.push_back(testing_support::normalErrorDeg(far, truth, guessed));
            toldDeg.push_back(testing_support::normalErrorDeg(far, truth, chosen));
        }
    }
    std::printf(
        "board 2.5 m away, camera 30 deg oblique: worst normal error %.2f deg by the fit "
        "alone, %.2f deg told the level orientation\n",
        percentile(plainDeg, 1.0), percentile(toldDeg, 1.0));
    // Whether the fit alone flips here depends on how the few pixels of board fall (on this
    // render it takes the mirror pose, 74° off, for one tilt); told the expected orientation the
    // detector must never do worse, and never flip.
    EXPECT_LE(percentile(toldDeg, 1.0), percentile(plainDeg, 1.0) + 1e-9);
    EXPECT_LT(percentile(toldDeg, 1.0), 10.0);  // a weak pose (40 px of board), not a flip

    // The first pose after a loss: the frame tracker keeps the last fresh orientation across
    // the loss (here with no level reference to fall back on) and the detector decides by it.
    // The fresh pose comes from the same camera nearer the plate (the same view direction, so
    // the same normal in the camera's frame): from 2.5 m the tracker refuses the board's own
    // pose for its doubt, as it should, so what is checked there is the detector's choice.
    twin::CameraPose near = oblique;
    near.translation = cv::Vec3d(0, 0, 0.8) - oblique.rotation * cv::Vec3d(0, 0, 0.10);
    const twin::CameraRenderer nearer(renderer.camera(), near, board);
    std::vector<double> afterLossDeg;
    int refusedForDoubt = 0;
    for (double a : {-6.0, 0.0, 6.0}) {
        for (double b : {-6.0, 0.0, 6.0}) {
            const kinematics::PlatePose truth{degToRad(a), degToRad(b), 0.0, 0.0, 0.0, 0.10};
            FrameTracker eye(board, renderer.camera(), BallDetectorSettings{});
            ASSERT_TRUE(eye.plate(nearer.render(truth), 0.0).usable.found);
            const cv::Mat hidden(720, 1280, CV_8UC3, cv::Scalar(40, 40, 40));
            for (int k = 1; k <= 10; ++k)
                eye.plate(hidden, k / 30.0);  // lost after 0.2 s
            const PlateInFrame again = eye.plate(far.render(truth), 0.5);
            ASSERT_TRUE(again.seen.found) << again.seen.reason;
            afterLossDeg.push_back(testing_support::normalErrorDeg(far, truth, again.seen));
            if (!again.usable.found) {
                EXPECT_NE(again.problem.find("in doubt"), std::string::npos) << again.problem;
                ++refusedForDoubt;
            }
        }
    }
    std::printf("first pose after a loss: worst normal error %.2f deg, %d of 9 refused for doubt\n",
                percentile(afterLossDeg, 1.0), refusedForDoubt);
    EXPECT_LT(percentile(afterLossDeg, 1.0), 10.0);
}

TEST_F(PlatePose, AHiddenBoardIsReportedNotGuessed) {
    cv::Mat image = renderer.render({});
    image.setTo(cv::Scalar(40, 40, 40));
    const PlateObservation seen = detector.detect(image);
    EXPECT_FALSE(seen.found);
    EXPECT_EQ(seen.reason, "no markers");
}

// The ball's outline 2 mm from a chessboard corner. A full search loses that corner anyway (the
// ball hides part of a marker beside it); the tracked fast path finds every saddle and would
// use it, its refinement window reaching the ball's edge. Once the detector knows where the ball
// is, no corner that near is used, on either path, and the pose stays as good.
TEST_F(PlatePose, CornersByTheBallsOutlineAreLeftOut) {
    const kinematics::PlatePose truth{degToRad(4.0), degToRad(-3.0), 0.0, 0.0, 0.0, 0.10};
    const double ballRadiusM = 0.020;
    const cv::Mat image = renderer.render(truth, {0.018 + ballRadiusM + 0.002, 0.018}, ballRadiusM);
    const PlateObservation searchedBlind = detector.detect(image);
    ASSERT_TRUE(searchedBlind.found) << searchedBlind.reason;
    const PlateObservation trackedBlind = detector.detect(image, searchedBlind);
    ASSERT_TRUE(trackedBlind.found) << trackedBlind.reason;
    const BallObservation ball =
        BallDetector(board, renderer.camera(), BallDetectorSettings{}).detect(image, searchedBlind);
    ASSERT_TRUE(ball.found) << ball.reason;
    auto cornersNearTheBall = [&](const PlateObservation& seen) {
        int near = 0;
        for (const auto& c : seen.cornerPixels)
            near += cv::norm(cv::Point2d(c) - ball.imageCentre) < ball.radiusPx + 10.0;
        return near;
    };
    ASSERT_GE(cornersNearTheBall(trackedBlind), 1);

    PlateDetector warned = detector;
    warned.setBallToAvoid(cv::Vec3d(ball.imageCentre.x, ball.imageCentre.y, ball.radiusPx));
    const PlateObservation searched = warned.detect(image);
    const PlateObservation tracked = warned.detect(image, searchedBlind);
    for (const PlateObservation* seen : {&searched, &tracked}) {
        ASSERT_TRUE(seen->found) << seen->reason;
        EXPECT_EQ(cornersNearTheBall(*seen), 0);
        EXPECT_LT(normalErrorDeg(truth, *seen), 0.3);
    }
    EXPECT_EQ(tracked.corners, trackedBlind.corners - cornersNearTheBall(trackedBlind));
    std::printf(
        "ball 2 mm from a corner: tracked blind %d corners (%d by the ball) %.3f deg, "
        "warned %d corners %.3f deg; searched %d corners %.3f deg\n",
        trackedBlind.corners, cornersNearTheBall(trackedBlind), normalErrorDeg(truth, trackedBlind),
        tracked.corners, normalErrorDeg(truth, tracked), searched.corners,
        normalErrorDeg(truth, searched));
}

// Only one corner of the board in sight: the detector still fits a pose to what little it sees,
// but its points span a small part of the board, and the tracker refuses it saying so; the
// whole board spans it all.
TEST_F(PlatePose, APoseFromOneCornerOfTheBoardIsRefusedForItsSpread) {
    const kinematics::PlatePose level{};
    const cv::Mat image = renderer.render(level);
    const PlateObservation whole = detector.detect(image);
    ASSERT_TRUE(whole.found);
    EXPECT_GT(whole.coverage, 0.9);
    // The first row of corners bounds the board's first squares; keep a growing patch around
    // the first corner until the detector fits a pose to it.
    const cv::Point2f first = whole.cornerPixels.front();
    const double squarePx = cv::norm(whole.cornerPixels[1] - whole.cornerPixels[0]);
    bool refusedOne = false;
    for (double squares = 1.0; squares <= 2.5 && !refusedOne; squares += 0.25) {
        const int half = static_cast<int>(squares * squarePx);
        const cv::Rect keep = cv::Rect(cv::Point(int(first.x) - half, int(first.y) - half),
                                       cv::Size(2 * half, 2 * half)) &
                              cv::Rect(0, 0, image.cols, image.rows);
        cv::Mat patch(image.size(), image.type(), cv::Scalar::all(128));
        image(keep).copyTo(patch(keep));
        const PlateObservation seen = PlateDetector(board, renderer.camera()).detect(patch);
        if (!seen.found || seen.coverage >= 0.2)
            continue;
        PlateTracker tracker;
        const TrackedPlate tracked = tracker.update(seen, 0.0);
        EXPECT_FALSE(tracked.usable());
        EXPECT_NE(tracked.rejected.find("of the board (a pose needs 20 %)"), std::string::npos)
            << tracked.rejected;
        refusedOne = true;
    }
    EXPECT_TRUE(refusedOne) << "no patch gave a pose of bunched points to refuse";
}

// The fit a pose may have follows the camera: four times its noise (a still plate's fit, or
// the calibration's residual), never under 0.6 px, and 1 px when nothing is known.
TEST(PoseFitLimit, FollowsTheCamerasOwnNoise) {
    EXPECT_DOUBLE_EQ(reprojectionLimitPx(std::nullopt), 1.0);
    EXPECT_DOUBLE_EQ(reprojectionLimitPx(0.07), 0.6);  // 1 px is not good enough there
    EXPECT_DOUBLE_EQ(reprojectionLimitPx(0.3), 1.2);   // a depth camera's 1.05 px views pass
    CameraCalibration noisy = twinCamera();
    noisy.reprojectionErrorPx = 0.5;
    EXPECT_DOUBLE_EQ(PlateDetector(plateBoard(), noisy).maxReprojectionPx(), 2.0);
    PlateDetector measured(plateBoard(), noisy);
    measured.setCornerNoisePx(0.1);  // a still plate says the camera is better than that
    EXPECT_DOUBLE_EQ(measured.maxReprojectionPx(), 0.6);
}

}  // namespace
}  // namespace ballplate::vision
