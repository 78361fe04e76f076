#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../test_paths.hpp"
#include "ballplate/twin/camera_renderer.hpp"

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "ballplate/control/rounded_loop.hpp"
#include "ballplate/control/trajectory.hpp"
#include "ballplate/pipeline/capture_feed.hpp"
#include "ballplate/pipeline/level_capture.hpp"
#include "loop_fixture.hpp"

namespace ballplate::pipeline {
namespace {

using namespace testing_support;
namespace fs = std::filesystem;

// The whole live pipeline on rendered frames: the ball dropped 7 cm off-centre comes to the
// centre and stays within a millimetre and a half (the vision issue measured 0.4 mm holds).
TEST(ControlLoop, BalancesTheTwinsBallThroughRenderedFrames) {
    auto loop = twinLoop();
    LoopSettings settings;  // balance, setpoint at the centre
    double sumSquares = 0.0;
    int n = 0;
    for (int i = 0; i < 300; ++i) {  // 10 s at 30 fps
        const LoopSnapshot s = loop->tick(settings).value();
        ASSERT_TRUE(s.twinBallOnPlate) << "fell at tick " << i;
        EXPECT_TRUE(s.plateFound) << s.plateProblem;
        for (double p : s.pulsesUs)
            ASSERT_TRUE(std::isfinite(p));
        if (s.timeS > 6.0) {
            sumSquares += s.twinBallXM * s.twinBallXM + s.twinBallYM * s.twinBallYM;
            ++n;
        }
    }
    const double rmsMm = 1000.0 * std::sqrt(sumSquares / n);
    std::printf("hold after 6 s: %.2f mm RMS\n", rmsMm);
    EXPECT_LT(rmsMm, 1.5);
}

// The live loop runs a sequence through the rendered camera: each target is done after its
// dwell, by where the vision sees the ball, and the snapshot tells the progress; a new target
// setting (no sequence) stops it.
TEST(ControlLoop, RunsASequenceByWhereTheCameraSeesTheBall) {
    auto loop = twinLoop();
    LoopSettings settings;
    for (auto [x, y] : {std::pair{0.06, 0.0}, {-0.04, 0.05}, {0.0, -0.06}}) {
        control::SequenceTarget t;
        t.point = {x, y};
        t.toleranceM = 0.015;
        t.dwellS = 1.0;
        t.timeoutS = 6.0;
        settings.target.sequence.push_back(t);
    }
    int highestIndex = 0;
    LoopSnapshot s;
    for (int i = 0; i < 30 * 12 && !s.sequenceFinished; ++i) {
        s = loop->tick(settings).value();
        ASSERT_TRUE(s.twinBallOnPlate) << "fell at tick " << i;
        ASSERT_EQ(s.sequenceTargets, 3);
        EXPECT_GE(s.sequenceIndex, highestIndex);  // never goes back
        highestIndex = s.sequenceIndex;
        if (!s.sequenceFinished) {
            const auto& p = settings.target.sequence[s.sequenceIndex].point;
            EXPECT_DOUBLE_EQ(s.setpoint.xM, p.xM);
        }
    }
    ASSERT_TRUE(s.sequenceFinished);
    EXPECT_TRUE(s.sequenceSucceeded);
    EXPECT_EQ(s.sequenceIndex, 3);
    // Three dwells of a second and three moves: well under the 18 s of time-outs.
    EXPECT_GT(s.sequenceElapsedS, 3.0);
    EXPECT_LT(s.sequenceElapsedS, 9.0);
    std::printf("sequence of 3 done in %.2f s of twin time\n", s.sequenceElapsedS);
    settings.target.sequence.clear();
    s = loop->tick(settings).value();
    EXPECT_EQ(s.sequenceTargets, 0);
}

// Within half a degree: one PCA9685 tick turns a horn 0.44°, and a servo stops up to half its
// 5 µs dead band short of a new pulse.
TEST(ControlLoop, ManualTiltMovesTheTwinsPlateAndIsClampedToTheLimit) {
    auto loop = twinLoop();
    LoopSettings settings;
    settings.mode = LoopMode::Manual;
    settings.manualTilt = {degToRad(6.0), degToRad(-3.0)};
    LoopSnapshot s = runTicks(*loop, settings, 30);
    EXPECT_NEAR(radToDeg(s.twinPlateTilt.alphaRad), 6.0, 0.5);
    EXPECT_NEAR(radToDeg(s.twinPlateTilt.betaRad), -3.0, 0.5);
    EXPECT_FALSE(s.commandSaturated);
    // The tilt measured from the image against the level the twin started at (vision's bound
    // for the plate normal is 0.5° at p95; this is one frame).
    ASSERT_TRUE(s.measuredTiltValid);
    EXPECT_NEAR(radToDeg(s.measuredTilt.alphaRad), radToDeg(s.twinPlateTilt.alphaRad), 0.3);
    EXPECT_NEAR(radToDeg(s.measuredTilt.betaRad), radToDeg(s.twinPlateTilt.betaRad), 0.3);

    settings.manualTilt = {degToRad(15.0), 0.0};
    settings.tiltLimitRad = degToRad(8.0);
    s = runTicks(*loop, settings, 30);
    EXPECT_TRUE(s.commandSaturated);
    EXPECT_NEAR(tiltDeg(s.commandTilt), 8.0, 1e-9);
    EXPECT_NEAR(radToDeg(s.twinPlateTilt.alphaRad), 8.0, 0.5);
}

// The live loop bounds every command by the tilt from level, in a jog and under the
// controller: a diagonal jog of 18° on each axis (25° from level) and a far diagonal setpoint
// that saturates the controller both stay within the 20° of the rig file.
TEST(ControlLoop, NoCommandIsPastTheRigsTiltLimitFromLevel) {
    auto loop = twinLoop();
    const double limitDeg = radToDeg(shippedRig().tiltLimitRad);
    LoopSettings settings;
    settings.mode = LoopMode::Manual;
    settings.manualTilt = {degToRad(18.0), degToRad(18.0)};
    LoopSnapshot s = runTicks(*loop, settings, 10);
    EXPECT_TRUE(s.commandSaturated);
    EXPECT_NEAR(radToDeg(kinematics::tiltFromLevelRad(s.commandTilt)), limitDeg, 1e-6);
    settings.mode = LoopMode::Balance;
    settings.target.point = {0.09, 0.09};
    double steepestDeg = 0.0;
    for (int i = 0; i < 60; ++i) {
        s = loop->tick(settings).value();
        steepestDeg = std::max(steepestDeg, radToDeg(kinematics::tiltFromLevelRad(s.commandTilt)));
    }
    EXPECT_LE(steepestDeg, limitDeg + 1e-9);
    EXPECT_GT(steepestDeg, 0.5 * limitDeg);  // the setpoint asks for a steep tilt
}

// On the rig the operator levels the plate and captures the reference; tilts are then measured
// against it (here off by no more than the level's own tick rounding and the vision error).
TEST(ControlLoop, ACapturedLevelReferenceMeasuresTiltsAgainstIt) {
    auto loop = twinLoop();
    LoopSettings settings;
    settings.mode = LoopMode::Level;
    runTicks(*loop, settings, 30);
    loop->captureLevelReference();
    settings.mode = LoopMode::Manual;
    settings.manualTilt = {degToRad(-4.0), degToRad(5.0)};
    const LoopSnapshot s = runTicks(*loop, settings, 30);
    ASSERT_TRUE(s.measuredTiltValid);
    EXPECT_NEAR(radToDeg(s.measuredTilt.alphaRad), radToDeg(s.twinPlateTilt.alphaRad), 0.3);
    EXPECT_NEAR(radToDeg(s.measuredTilt.betaRad), radToDeg(s.twinPlateTilt.betaRad), 0.3);
}

// A level taken over many frames of the still plate: their mean, with how many and how far they
// spread; moving the plate before enough frames were seen drops the capture and says so.
TEST(ControlLoop, ALevelCaptureAveragesFramesOfTheStillPlate) {
    auto loop = twinLoop();
    LoopSettings settings;
    settings.mode = LoopMode::Level;
    runTicks(*loop, settings, 30);
    loop->captureLevelReference(20);
    LoopSnapshot s = runTicks(*loop, settings, 10);
    EXPECT_GT(s.levelCaptureFrames, 5);  // under way
    s = runTicks(*loop, settings, 15);
    EXPECT_EQ(s.levelCaptureFrames, 0);
    EXPECT_TRUE(s.levelCaptureProblem.empty()) << s.levelCaptureProblem;
    ASSERT_TRUE(loop->levelReference().has_value());
    EXPECT_EQ(loop->levelReference()->frames, 20);
    // The twin renders a still plate the same each frame: no spread to speak of (the vision
    // tests measure it on noisy frames).
    EXPECT_LT(loop->levelReference()->spreadDeg, 0.05);
    ASSERT_TRUE(s.levelReference.has_value());
    EXPECT_EQ(s.levelReference->frames, 20);
    // The still plate's fits are the camera's noise (the twin's renders fit at 0.02–0.12 px),
    // and poses are held to four times it, at least 0.6 px.
    ASSERT_TRUE(s.cornerNoisePx.has_value());
    EXPECT_GT(*s.cornerNoisePx, 0.0);
    EXPECT_LT(*s.cornerNoisePx, 0.15);
    EXPECT_DOUBLE_EQ(s.poseFitLimitPx, std::max(0.6, 4.0 * *s.cornerNoisePx));
    settings.mode = LoopMode::Manual;
    settings.manualTilt = {degToRad(-4.0), degToRad(5.0)};
    s = runTicks(*loop, settings, 30);
    EXPECT_NEAR(radToDeg(s.measuredTilt.alphaRad), radToDeg(s.twinPlateTilt.alphaRad), 0.3);
    EXPECT_NEAR(radToDeg(s.measuredTilt.betaRad), radToDeg(s.twinPlateTilt.betaRad), 0.3);

    // Commanded off level, the plate is not taken as level: the tilt is named.
    loop->captureLevelReference(20);
    s = runTicks(*loop, settings, 25);
    EXPECT_NE(s.levelCaptureProblem.find("-4.00"), std::string::npos) << s.levelCaptureProblem;
    EXPECT_NE(s.levelCaptureProblem.find("not level"), std::string::npos);
    EXPECT_EQ(s.levelCaptureFrames, 0);
    EXPECT_EQ(loop->levelReference()->frames, 20);  // the earlier one stands

    settings.manualTilt = {};
    s = runTicks(*loop, settings, 30);
    loop->captureLevelReference(20);
    settings.manualTilt = {degToRad(2.0), degToRad(5.0)};
    s = runTicks(*loop, settings, 25);
    EXPECT_NE(s.levelCaptureProblem.find("moved"), std::string::npos);
    EXPECT_EQ(loop->levelReference()->frames, 20);  // the earlier one stands
}

TEST(ControlLoop, GainChangesReachTheController) {
    auto loop = twinLoop();
    LoopSettings settings;
    settings.gains.x = control::PidGains::fromOperatorUnits(0.9, 0.05, 0.5, 0.01);
    runTicks(*loop, settings, 2);
    EXPECT_NEAR(loop->gains().x.kpDegPerCm(), 0.9, 1e-12);
    EXPECT_NEAR(loop->gains().x.kiDegPerCmS(), 0.05, 1e-12);
    EXPECT_NEAR(loop->gains().y.kpDegPerCm(), control::defaultControllerGains().y.kpDegPerCm(),
                1e-12);
}

TEST(ControlLoop, RefusesBadSettingsAndKeepsTheLastGoodOnes) {
    auto loop = twinLoop();
    LoopSettings good;
    good.gains.x = control::PidGains::fromOperatorUnits(1.1, 0.0, 0.6, 0.01);
    runTicks(*loop, good, 2);
    LoopSettings bad = good;
    bad.ball.hsv.hueMin = 200;
    bad.gains.x.kpRadPerM = -1.0;
    const LoopSnapshot s = runTicks(*loop, bad, 3);
    EXPECT_NE(s.settingsProblem.find("hue"), std::string::npos) << s.settingsProblem;
    EXPECT_TRUE(s.ballFound) << s.ballProblem;  // the old colour window still finds it
    EXPECT_NEAR(loop->gains().x.kpDegPerCm(), 1.1, 1e-12);
}

TEST(ControlLoop, TrimsShiftEachServosPulse) {
    auto plain = twinLoop();
    auto trimmed = twinLoop();
    LoopSettings settings;
    settings.mode = LoopMode::Level;
    const LoopSnapshot a = runTicks(*plain, settings, 3);
    settings.trimUs = {12.0, 0.0, -7.5};
    const LoopSnapshot b = runTicks(*trimmed, settings, 3);
    // The planner trims before it rounds to the PCA9685's ticks, so each pulse is a whole
    // number of ticks (4.88 µs). Trimmed or not it aims at the same horn angles, each plan
    // taking the floor or the ceiling tick of its exact pulse (whichever gives the closer
    // tilt), so each pulse less its trim is within two ticks of the untrimmed one.
    const double tickUs = 1e6 * 122 / 25e6;
    const std::array<double, 3> trims{12.0, 0.0, -7.5};
    for (int leg = 0; leg < 3; ++leg) {
        EXPECT_NEAR(b.pulsesUs[leg] - trims[leg], a.pulsesUs[leg], 2.0 * tickUs)
            << "servo " << leg + 1;
        const double ticks = b.pulsesUs[leg] / tickUs;
        EXPECT_NEAR(ticks, std::round(ticks), 1e-6) << "servo " << leg + 1;
    }
}

// The overlay's setpoint is projected through the measured plate pose: with the ball resting
// at the plate's centre (straight under the camera, so no parallax) both land together.
TEST(ControlLoop, OverlayPutsTheSetpointWhereTheBallIs) {
    auto loop = twinLoop();
    loop->twinFeed()->placeBall(0.0, 0.0);
    LoopSettings settings;
    settings.mode = LoopMode::Level;
    const LoopSnapshot s = runTicks(*loop, settings, 5);
    ASSERT_TRUE(s.overlay.ballFound && s.overlay.setpointValid);
    EXPECT_LT(cv::norm(s.overlay.ballCentre - s.overlay.setpoint), 2.0);
    EXPECT_EQ(s.overlay.plateOutline.size(), 72u);
    EXPECT_GE(s.overlay.boardCorners.size(), 12u);  // of 16; the ball may hide a few
    // The outline is a circle of the plate's 15 cm radius: 1100 px × 0.15 m / 0.5 m ≈ 330 px.
    const double r = cv::norm(s.overlay.plateOutline[0] - s.overlay.axes[0]);
    EXPECT_NEAR(r, 1100.0 * 0.15 / 0.5, 15.0);
}

TEST(ControlLoop, FollowsADrawnPath) {
    auto loop = twinLoop();
    loop->twinFeed()->placeBall(0.0, 0.0);
    LoopSettings settings;
    settings.target.drawnPath = {{-0.04, -0.04}, {0.04, -0.04}, {0.04, 0.04}, {-0.04, 0.04}};
    settings.target.drawnPathSpeedMps = 0.04;  // one lap in 8 s
    double worst = 0.0;
    for (int i = 0; i < 450; ++i) {
        const LoopSnapshot s = loop->tick(settings).value();
        ASSERT_TRUE(s.twinBallOnPlate);
        if (s.timeS > 5.0)
            worst = std::max(
                worst, std::hypot(s.twinBallXM - s.setpoint.xM, s.twinBallYM - s.setpoint.yM));
    }
    std::printf("drawn square at 4 cm/s: worst error %.1f mm\n", worst * 1000);
    // The corners are arcs now (12 mm worst when they were sharp turns the ball cut).
    EXPECT_LT(worst, 0.004);
}

// A drawn path's laps are learnt as a generated path's are: a rounded 8 cm square walked at
// 8 cm/s (a lap of 3.3 s), through rendered frames, is followed closer over laps 4-7 learnt than
// not.
TEST(ControlLoop, LearnsADrawnPathLapByLap) {
    LoopSettings settings;
    settings.target.drawnPath = {{-0.04, -0.04}, {0.04, -0.04}, {0.04, 0.04}, {-0.04, 0.04}};
    settings.target.drawnPathSpeedMps = 0.08;
    const double lapS = control::drawnPathLoop(settings.target.drawnPath, 0.08).lapS(0.08);
    double rmsMm[2] = {};
    int lapsLearnt = 0;
    for (int learn = 0; learn < 2; ++learn) {
        auto loop = twinLoop();
        loop->twinFeed()->placeBall(0.0, 0.0);
        settings.learnLaps = learn == 1;
        double sum = 0.0;
        int n = 0;
        LoopSnapshot s;
        do {
            s = loop->tick(settings).value();
            ASSERT_TRUE(s.twinBallOnPlate) << "learnt " << learn << " at " << s.timeS << " s";
            if (s.timeS > 3.0 * lapS) {
                sum += std::pow(s.twinBallXM - s.setpoint.xM, 2) +
                       std::pow(s.twinBallYM - s.setpoint.yM, 2);
                ++n;
            }
        } while (s.timeS < 7.0 * lapS);
        rmsMm[learn] = 1000.0 * std::sqrt(sum / n);
        if (learn == 1)
            lapsLearnt = s.lapsLearnt;
    }
    std::printf("drawn square at 8 cm/s, laps 4-7: %.2f mm learnt, %.2f mm not (%d laps learnt)\n",
                rmsMm[1], rmsMm[0], lapsLearnt);
    EXPECT_GE(lapsLearnt, 5);
    EXPECT_LT(rmsMm[1], 0.8 * rmsMm[0]);
}

// A ball knocked off the plate: the loop says so and levels the plate.
TEST(ControlLoop, ALostBallLevelsThePlate) {
    auto loop = twinLoop();
    LoopSettings settings;
    runTicks(*loop, settings, 30);
    loop->twinFeed()->pushBall(1.5, 0.0);
    const LoopSnapshot s = runTicks(*loop, settings, 60);
    EXPECT_FALSE(s.twinBallOnPlate);
    EXPECT_FALSE(s.ballFound);
    EXPECT_FALSE(s.ballProblem.empty());
    EXPECT_LT(tiltDeg(s.commandTilt), 0.01);
}

// Frames with no board in them (a hand over the lens): no plate, no ball, a level plate, and
// nothing that is not a number.
TEST(ControlLoop, AHiddenBoardIsReportedAndThePlateStaysLevel) {
    const fs::path folder = ballplate::testing::scratchFolder("ballplate_blank_frames");
    for (int i = 0; i < 5; ++i)
        cv::imwrite((folder / cv::format("f%d.png", i)).string(),
                    cv::Mat(720, 1280, CV_8UC3, cv::Scalar(20, 20, 20)));
    const auto rig = shippedRig();
    const auto assets = shippedAssets();
    ControlLoop loop(rig, assets.board, assets.camera,
                     std::make_unique<CaptureFeed>(folder.string(), 0, 0, 0, 500.0));
    for (int i = 0; i < 5; ++i) {
        const LoopSnapshot s = loop.tick(LoopSettings{}).value();
        EXPECT_FALSE(s.plateFound);
        EXPECT_EQ(s.plateProblem, "no markers");
        EXPECT_FALSE(s.ballFound);
        EXPECT_LT(tiltDeg(s.commandTilt), 1e-9);
        for (double p : s.pulsesUs)
            EXPECT_TRUE(std::isfinite(p));
    }
    EXPECT_FALSE(loop.tick(LoopSettings{}).has_value());  // the folder has ended
    fs::remove_all(folder);
}

// A drawn path is walked at its speed along its strokes, its corners rounded to arcs that ask
// at most 0.2 m/s² of the ball (12.5 mm at 5 cm/s), and round again.
TEST(DrawnPath, MovesAlongThePolylineAtTheGivenSpeedRoundsItsCornersAndLoops) {
    const std::vector<control::PathPoint> path = {{0, 0}, {0.1, 0}, {0.1, 0.1}};
    double worstAccel = 0.0, lowest = 1.0, rightmost = -1.0, top = -1.0;
    bool crossedFirstLegMiddle = false;
    for (double t = 0.0; t < 8.0; t += 0.005) {
        const auto s = control::drawnPathSetpoint(path, 0.05, t);
        EXPECT_NEAR(std::hypot(s.vxMps, s.vyMps), 0.05, 1e-12) << t;
        worstAccel = std::max(worstAccel, std::hypot(s.axMps2, s.ayMps2));
        lowest = std::min(lowest, s.yM);
        rightmost = std::max(rightmost, s.xM);
        top = std::max(top, s.yM);
        crossedFirstLegMiddle =
            crossedFirstLegMiddle || (std::abs(s.xM - 0.05) < 0.001 && std::abs(s.yM) < 1e-12);
    }
    EXPECT_LE(worstAccel, control::kCornerAccelerationMps2 + 1e-9);
    EXPECT_TRUE(crossedFirstLegMiddle);  // straight parts lie on the strokes
    EXPECT_NEAR(lowest, 0.0, 1e-12);     // never outside the drawn corners
    EXPECT_NEAR(rightmost, 0.1, 1e-12);
    // The 135° corner at (0.1, 0.1) is cut: its arc (r = 12.5 mm) leaves the upward stroke
    // r·tan 67.5° below the corner and tops out r above that.
    const double r = 0.05 * 0.05 / control::kCornerAccelerationMps2;
    EXPECT_NEAR(top, 0.1 - r * std::tan(67.5 * M_PI / 180.0) + r, 1e-4);
    EXPECT_EQ(control::drawnPathSetpoint({{0.02, 0.03}}, 0.05, 7.0).xM, 0.02);
}

}  // namespace
}  // namespace ballplate::pipeline

namespace ballplate::pipeline {
namespace {

// V4L2 stamps a buffer on CLOCK_MONOTONIC; OpenCV 4.6 hands it out as CAP_PROP_POS_MSEC.
TEST(FrameExposure, APlausibleBackendStampIsTheExposureOnTheLoopClock) {
    const double loopStart = 5000.0;  // the monotonic clock when the loop's clock read 0
    const auto stamped = exposureOf(10.000, loopStart + 9.930, loopStart, 0.050);
    EXPECT_TRUE(stamped.fromStamp);
    EXPECT_NEAR(stamped.exposureS, 9.930, 1e-9);
}

TEST(FrameExposure, WithoutAStampTheMeasuredCaptureLatencyIsTakenOff) {
    const auto unstamped = exposureOf(10.0, std::nullopt, 5000.0, 0.120);
    EXPECT_FALSE(unstamped.fromStamp);
    EXPECT_NEAR(unstamped.exposureS, 9.880, 1e-9);
}

TEST(FrameExposure, AStampOnAnotherClockOrFromTheFutureIsNotBelieved) {
    // A wall-clock stamp (seconds since 1970) against a monotonic loop start.
    const auto wall = exposureOf(10.0, 1.7e9, 5000.0, 0.1);
    EXPECT_FALSE(wall.fromStamp);
    EXPECT_NEAR(wall.exposureS, 9.9, 1e-9);
    const auto future = exposureOf(10.0, 5010.2, 5000.0, 0.1);
    EXPECT_FALSE(future.fromStamp);
    const auto stale = exposureOf(10.0, 5009.0, 5000.0, 0.1);  // a second old
    EXPECT_FALSE(stale.fromStamp);
}

TEST(FrameExposure, ARecordingKeepsItsOwnTimesAndTheLatencyIsChecked) {
    const auto folder = std::filesystem::path(ballplate::testing::scratchPath("exposure_frames"));
    std::filesystem::create_directories(folder);
    cv::imwrite((folder / "0000.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(90)));
    cv::imwrite((folder / "0001.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(90)));
    CaptureFeed feed(folder.string(), 0, 0, 0, 500.0);
    EXPECT_THROW(feed.setCaptureLatencyS(-0.1), std::invalid_argument);
    feed.setCaptureLatencyS(0.1);
    Frame a, b;
    ASSERT_TRUE(feed.next(&a) && feed.next(&b));
    EXPECT_DOUBLE_EQ(a.exposureS, a.availableS);  // a recording is not a camera
    EXPECT_NEAR(b.exposureS - a.exposureS, 1.0 / 500.0, 1e-12);
}

}  // namespace
// Only a whole-board pose of a plate commanded level becomes the level: none, one from the
// markers alone (degrees off in tilt) or one commanded elsewhere is refused, saying which.
TEST(LevelCapture, TakesOnlyAWholeBoardPoseOfAPlateCommandedLevel) {
    LevelCapture capture;
    vision::PlateObservation plate;
    EXPECT_THROW(capture.start(plate, {}, {}, 1), std::runtime_error);
    plate.found = true;
    plate.fromMarkers = true;
    try {
        capture.start(plate, {}, {}, 1);
        ADD_FAILURE() << "a marker-only pose was taken as level";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("too little of the board"), std::string::npos);
    }
    EXPECT_FALSE(capture.reference().has_value());
    plate.fromMarkers = false;
    EXPECT_FALSE(capture.start(plate, {degToRad(2.0), 0.0}, {}, 1));
    LoopSnapshot s;
    capture.observe(plate, {}, LoopMode::Level, &s);
    EXPECT_NE(s.levelCaptureProblem.find("commanded to α 2.00°"), std::string::npos)
        << s.levelCaptureProblem;
    EXPECT_TRUE(capture.start(plate, {}, {}, 1));
    EXPECT_TRUE(capture.reference().has_value());
}

}  // namespace ballplate::pipeline
