#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "../test_paths.hpp"
#include "ballplate/commission/commissioning.hpp"
#include "ballplate/commission/on_the_twin.hpp"
#include "ballplate/common/small_file.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/tuning/performance.hpp"

namespace ballplate::commission {
namespace {

config::RigConfig shippedRig() {
    return config::loadRigConfig(config::findDataFile("calib/rig.json"));
}

// The rig the commissioning is not told about (the example): a slow camera, faster
// servos, horns off level, servo 2's pulse map 5 % and 15 µs off, a 60 fps camera, a solid ball
// with some rolling loss.
twin::TwinParams hiddenRig() {
    twin::TwinParams p;
    p.cameraLatencyS = 0.120;
    p.servoSpeedDegPerS = 250.0;
    p.servoTrimErrorDeg = {1.5, -1.0, 0.8};
    p.servoPulseScale = {1.0, 1.05, 1.0};
    p.servoPulseOffsetUs = {0.0, 15.0, 0.0};
    p.cameraFps = 60.0;
    p.ballRollingFraction = 5.0 / 7.0;
    p.rollingDampingPerS = 0.4;
    return p;
}

// A camera with its lens cap on: frames arrive, nothing is in them.
class CappedFeed : public pipeline::FrameFeed {
  public:
    explicit CappedFeed(pipeline::FrameFeed& inner) : inner_(inner) {}
    bool next(pipeline::Frame* frame) override {
        const bool ok = inner_.next(frame);
        frame->image.setTo(cv::Scalar::all(0));
        return ok;
    }
    std::string name() const override { return inner_.name(); }
    pipeline::FeedKind kind() const override { return pipeline::FeedKind::Camera; }

  private:
    pipeline::FrameFeed& inner_;
};

// A camera unplugged after `frames` frames: its reads then fail, as CaptureFeed's do.
class UnpluggedAfter : public pipeline::FrameFeed {
  public:
    UnpluggedAfter(pipeline::FrameFeed& inner, int frames) : inner_(inner), left_(frames) {}
    bool next(pipeline::Frame* frame) override {
        if (left_-- <= 0)
            throw config::ConfigError("camera 0: the camera stopped delivering frames");
        return inner_.next(frame);
    }
    std::string name() const override { return inner_.name(); }
    pipeline::FeedKind kind() const override { return pipeline::FeedKind::Camera; }

  private:
    pipeline::FrameFeed& inner_;
    int left_;
};

enum class Camera { Stamped, Unstamped, Capped };

// A hidden twin seen through its rendered camera and the real vision pipeline, with the shipped
// rig file as what the commissioning is told.
struct Bench {
    explicit Bench(const twin::TwinParams& truth, Camera camera = Camera::Stamped)
        : rig(shippedRig()),
          assets(pipeline::loadTwinAssets()),
          feed(rig, truth, assets.board, assets.camera, 0.0),
          unstamped(feed),
          capped(feed),
          probe(camera == Camera::Stamped     ? static_cast<pipeline::FrameFeed&>(feed)
                : camera == Camera::Unstamped ? static_cast<pipeline::FrameFeed&>(unstamped)
                                              : static_cast<pipeline::FrameFeed&>(capped),
                feed.rig(), rig, assets.board, assets.camera, feed.levelReference()) {}

    CommissionReport run(const std::vector<Step>& steps, bool acceptFix = false) {
        return commissionRig(probe, rig, steps, feed.rig().health().roundTripS,
                             operatorOnTheTwin(feed, acceptFix));
    }

    config::RigConfig rig;
    pipeline::TwinAssets assets;
    pipeline::TwinFeed feed;
    WithoutFrameStamps unstamped;
    CappedFeed capped;
    PlateProbe probe;
};

// The pulse that puts a horn at γ (degrees), by a servo calibration.
double pulseAt(const kinematics::ServoCalibration& s, double gammaDeg) {
    return s.pulseAtZeroDegUs + s.usPerDeg * (s.hornLevelDeg + s.direction * gammaDeg);
}

// The hidden twin's true calibration of servo `leg`.
kinematics::ServoCalibration truthOf(const config::RigConfig& rig, const twin::TwinParams& p,
                                     int leg) {
    kinematics::ServoCalibration s = rig.servos[leg];
    s.hornLevelDeg += p.servoTrimErrorDeg[leg];
    s.usPerDeg *= p.servoPulseScale[leg];
    s.pulseAtZeroDegUs += p.servoPulseOffsetUs[leg];
    return s;
}

// The hidden twin's servo errors re-expressed against another rig file, so a controller
// using that file runs on the same physical servos.
twin::TwinParams hiddenAgainst(const config::RigConfig& told, const config::RigConfig& file) {
    twin::TwinParams p = hiddenRig();
    for (int leg = 0; leg < 3; ++leg) {
        const auto truth = truthOf(told, p, leg);
        p.servoTrimErrorDeg[leg] = truth.hornLevelDeg - file.servos[leg].hornLevelDeg;
        p.servoPulseScale[leg] = truth.usPerDeg / file.servos[leg].usPerDeg;
        p.servoPulseOffsetUs[leg] = truth.pulseAtZeroDegUs - file.servos[leg].pulseAtZeroDegUs;
    }
    return p;
}

// One commissioning of the hidden rig (a minute and a half of rig time), judged by the checks
// below, each against one of the figures.
std::unique_ptr<Bench> bench_;
std::unique_ptr<CommissionReport> report_;

void checkEveryStepRunsWellUnderThreeMinutesOfRigTime() {
    ASSERT_TRUE(report_->succeeded()) << report_->failure;
    EXPECT_TRUE(report_->servoCheck->allRight());
    EXPECT_LT(report_->durationS, 180.0);
}

// The trims and maps against the truth. The camera sees the plate's tilt, not its height, so an
// error common to all three horns (it lifts the plate, here by about 0.8° of horn) cannot be
// seen and is left out; the figures apply to the rest.
void checkTrimsWithinPointFifteenDegreesAndPulseMapsWithinThreeMicroseconds() {
    ASSERT_TRUE(report_->succeeded()) << report_->failure;
    const twin::TwinParams truth = hiddenRig();
    std::array<double, 3> levelErrorDeg{};
    double common = 0.0;
    for (int leg = 0; leg < 3; ++leg) {
        const auto t = truthOf(bench_->rig, truth, leg);
        levelErrorDeg[leg] =
            (pulseAt(report_->after.servos[leg], 0.0) - pulseAt(t, 0.0)) / t.usPerDeg;
        common += levelErrorDeg[leg] / 3.0;
    }
    for (int leg = 0; leg < 3; ++leg) {
        const auto t = truthOf(bench_->rig, truth, leg);
        const auto& found = report_->after.servos[leg];
        std::cout << "servo " << leg + 1 << ": trim off by " << levelErrorDeg[leg] - common
                  << " deg; map off by";
        EXPECT_NEAR(levelErrorDeg[leg] - common, 0.0, 0.15) << "servo " << leg + 1;
        for (double gammaDeg : {-15.0, -7.5, 0.0, 7.5, 15.0}) {
            const double offUs =
                pulseAt(found, gammaDeg) - pulseAt(t, gammaDeg) - common * t.usPerDeg;
            std::cout << " " << offUs;
            EXPECT_NEAR(offUs, 0.0, 3.0) << "servo " << leg + 1 << " at " << gammaDeg << " deg";
        }
        std::cout << " us (at -15, -7.5, 0, 7.5, 15 deg)\n";
        // The fitted map explains the poses better than the file's did.
        EXPECT_LT(report_->maps->residualAfterUs[leg], report_->maps->residualBeforeUs[leg]);
    }
    // The level command now comes out level within the PCA9685's pulse steps: each of three
    // pulses rounded by half a 4.9 µs step can add up to the tilt of one step.
    EXPECT_GT(report_->level->pwmStepTiltDeg, 0.05);
    EXPECT_LT(report_->level->residualTiltDeg, report_->level->pwmStepTiltDeg);
    EXPECT_LT(report_->level->residualTiltDeg, 0.2);
    EXPECT_GT(report_->level->initialTiltDeg, 0.5);
}

void checkDeadTimeWithinTenMillisecondsAndSlewWithinTenPercent() {
    ASSERT_TRUE(report_->timing) << report_->failure;
    const twin::TwinParams truth = hiddenRig();
    const RigTiming& t = *report_->timing;
    // Command → motion: the link, then on average half a PWM frame before the servo reads it.
    const double actuatorS = truth.linkLatencyS + 0.5 / truth.pwmFrequencyHz;
    EXPECT_TRUE(t.fromFrameTimestamps);
    EXPECT_NEAR(t.actuatorDeadTimeS, actuatorS, 0.010);
    EXPECT_NEAR(t.cameraLatencyS, truth.cameraLatencyS, 0.010);
    EXPECT_NEAR(t.endToEndS, actuatorS + truth.cameraLatencyS, 0.010);
    EXPECT_NEAR(t.slewDegPerS, truth.servoSpeedDegPerS, 0.10 * truth.servoSpeedDegPerS);
    EXPECT_NEAR(t.frameIntervalS, 1.0 / truth.cameraFps, 1e-4);
}

void checkBallGainWithinFivePercent() {
    ASSERT_TRUE(report_->ball) << report_->failure;
    const twin::TwinParams truth = hiddenRig();
    EXPECT_NEAR(report_->ball->rollingFraction, truth.ballRollingFraction,
                0.05 * truth.ballRollingFraction);
    // Damping is a small effect over a 2 s roll; it is reported, within a third.
    EXPECT_NEAR(report_->ball->dampingPerS, truth.rollingDampingPerS,
                truth.rollingDampingPerS / 3.0);
    EXPECT_EQ(report_->ball->rolls, 4);
}

// The twin built from what was identified steps like the hidden one, both driven by the same
// controller through the commissioned rig file.
void checkTheIdentifiedTwinSettlesAStepWithinTenPercentOfTheHiddenOne() {
    ASSERT_TRUE(report_->succeeded()) << report_->failure;
    const config::RigConfig& file = report_->after;
    const twin::TwinParams identified = report_->identifiedTwin();
    const twin::TwinParams hidden = hiddenAgainst(bench_->rig, file);
    const control::ControllerGains gains = control::defaultControllerGains();
    // The plain step: the feedback loop alone, whose settling the rig's timing and ball decide
    // (a planned step's is mostly the plan's).
    const tuning::Tests plainStep{false, false, false, true, false};
    const auto onHidden = tuning::measureOverSeeds(file, hidden, gains, {1, 2, 3}, plainStep);
    const auto onIdentified =
        tuning::measureOverSeeds(file, identified, gains, {1, 2, 3}, plainStep);
    ASSERT_TRUE(onHidden.plainStepSettlingS && onIdentified.plainStepSettlingS);
    std::cout << "10 cm plain step settles in " << *onHidden.plainStepSettlingS
              << " s on the hidden twin, " << *onIdentified.plainStepSettlingS
              << " s on the identified one\n";
    EXPECT_FALSE(onHidden.fell || onIdentified.fell);
    EXPECT_NEAR(*onIdentified.plainStepSettlingS, *onHidden.plainStepSettlingS,
                0.10 * *onHidden.plainStepSettlingS);
}

void checkWritesTheRigFileWithABackupAndATwinFileThatReadBack() {
    ASSERT_TRUE(report_->succeeded()) << report_->failure;
    const std::string dir = ballplate::testing::scratchPath("commission_files");
    std::filesystem::create_directories(dir);
    const std::string rigPath = dir + "/rig.json", twinPath = dir + "/twin.json";
    std::filesystem::copy_file(config::findDataFile("calib/rig.json"), rigPath,
                               std::filesystem::copy_options::overwrite_existing);
    const std::string before = readSmallFile(rigPath, 1 << 20).text;
    writeCommissionFiles(*report_, rigPath, twinPath);
    EXPECT_EQ(readSmallFile(rigPath + ".bak", 1 << 20).text, before);
    const config::RigConfig written = config::loadRigConfig(rigPath);
    for (int leg = 0; leg < 3; ++leg) {
        EXPECT_DOUBLE_EQ(written.servos[leg].hornLevelDeg, report_->after.servos[leg].hornLevelDeg);
        EXPECT_DOUBLE_EQ(written.servos[leg].usPerDeg, report_->after.servos[leg].usPerDeg);
    }
    // The camera's latency stays with the rig, for a camera that does not stamp its frames.
    ASSERT_TRUE(written.cameraLatencyS);
    EXPECT_DOUBLE_EQ(*written.cameraLatencyS, report_->timing->cameraLatencyS);
    // So does the ball's damping, for the estimator and the feedforward to make up (the fit's
    // figure, within the third the roll fit promises of the hidden rig's 0.4 /s).
    ASSERT_TRUE(report_->ball);
    ASSERT_TRUE(written.rollingDampingPerS);
    EXPECT_DOUBLE_EQ(*written.rollingDampingPerS, report_->ball->dampingPerS);
    EXPECT_NEAR(*written.rollingDampingPerS, hiddenRig().rollingDampingPerS,
                hiddenRig().rollingDampingPerS / 3.0);
    const twin::TwinParams twin = twin::loadTwinParamsFile(twinPath);
    EXPECT_DOUBLE_EQ(twin.servoSpeedDegPerS, report_->timing->slewDegPerS);
    EXPECT_DOUBLE_EQ(twin.cameraLatencyS, report_->timing->cameraLatencyS);
    EXPECT_DOUBLE_EQ(twin.ballRollingFraction, report_->ball->rollingFraction);
}

TEST(Commission, FindsAHiddenRigThroughItsOwnCamera) {
    bench_ = std::make_unique<Bench>(hiddenRig());
    report_ = std::make_unique<CommissionReport>(bench_->run(allSteps()));
    std::cout << commissionReportJson(*report_).dump(2) << "\n";
    {
        SCOPED_TRACE("EveryStepRunsWellUnderThreeMinutesOfRigTime");
        checkEveryStepRunsWellUnderThreeMinutesOfRigTime();
    }
    {
        SCOPED_TRACE("TrimsWithinPointFifteenDegreesAndPulseMapsWithinThreeMicroseconds");
        checkTrimsWithinPointFifteenDegreesAndPulseMapsWithinThreeMicroseconds();
    }
    {
        SCOPED_TRACE("DeadTimeWithinTenMillisecondsAndSlewWithinTenPercent");
        checkDeadTimeWithinTenMillisecondsAndSlewWithinTenPercent();
    }
    {
        SCOPED_TRACE("BallGainWithinFivePercent");
        checkBallGainWithinFivePercent();
    }
    {
        SCOPED_TRACE("TheIdentifiedTwinSettlesAStepWithinTenPercentOfTheHiddenOne");
        checkTheIdentifiedTwinSettlesAStepWithinTenPercentOfTheHiddenOne();
    }
    {
        SCOPED_TRACE("WritesTheRigFileWithABackupAndATwinFileThatReadBack");
        checkWritesTheRigFileWithABackupAndATwinFileThatReadBack();
    }
    report_.reset();
    bench_.reset();
}

// The sweep of the servo maps stays inside the rig file's tilt limit from level: on a rig
// limited to 7°, the ±12° grid keeps only its poses within 7°, and no pulses commanded in the
// run put the plate past it.
TEST(Commission, TheServoSweepKeepsInsideTheRigsTiltLimit) {
    Bench bench(twin::TwinParams{});
    bench.rig.tiltLimitRad = degToRad(7.0);
    double steepestDeg = 0.0;
    Operator person = operatorOnTheTwin(bench.feed, false);
    person.wantsToStop = [&] {
        kinematics::ServoAngles angles{};
        for (int leg = 0; leg < 3; ++leg)
            angles[leg] = bench.rig.servoMap().servoRadFor(leg, bench.probe.commanded()[leg]);
        if (const auto pose = kinematics::solveFk(bench.rig.geometry, angles)) {
            steepestDeg =
                std::max(steepestDeg, radToDeg(kinematics::tiltFromLevelRad(
                                          {pose.value().alphaRad, pose.value().betaRad})));
        }
        return false;
    };
    const CommissionReport report = commissionRig(bench.probe, bench.rig, {Step::ServoMaps},
                                                  bench.feed.rig().health().roundTripS, person);
    ASSERT_TRUE(report.succeeded()) << report.failure;
    EXPECT_LE(steepestDeg, 7.0 + 1e-6);
    EXPECT_GT(steepestDeg, 5.5);  // the ±6° poses ran
}

// The rig file takes each servo's gear play as the sweep sees it on reversals, less the dead
// band, for the pulse planner to take up: servos with 1.5° where the shipped file says 0.5°,
// and servos with none. The camera reads a reversal to a few hundredths of a degree of horn.
TEST(Commission, TheSweepWritesEachServosGearPlayToTheRigFile) {
    for (double playDeg : {1.5, 0.0}) {
        twin::TwinParams truth;
        truth.servoBacklashDeg = playDeg;
        Bench bench(truth);
        const CommissionReport report = bench.run({Step::ServoMaps});
        ASSERT_TRUE(report.succeeded()) << report.failure;
        for (int leg = 0; leg < 3; ++leg) {
            std::cout << "servo " << leg + 1 << ": " << playDeg << " deg of play, "
                      << report.after.servos[leg].backlashDeg << " written\n";
            EXPECT_DOUBLE_EQ(report.before.servos[leg].backlashDeg, 0.5);
            EXPECT_NEAR(report.after.servos[leg].backlashDeg, playDeg, 0.15) << leg;
            // The report says what the file gets.
            EXPECT_DOUBLE_EQ(
                commissionReportJson(report)["maps"]["backlash_deg"][leg].get<double>(),
                report.after.servos[leg].backlashDeg);
        }
    }
}

// Tuning on a commissioned twin with a rig file commissioning never wrote tunes for a loop that
// does not know the rig's play: tune says where the file departs from the twin, and only there.
TEST(Commission, SaysWhereARigFileIsNotTheTwinsAsCommissioningWritesIt) {
    const config::RigConfig shipped = shippedRig();
    EXPECT_TRUE(rigFileMisfits(shipped, twin::TwinParams{}).empty());
    twin::TwinParams loose;
    loose.servoBacklashDeg = 1.9;
    loose.rollingDampingPerS = 0.4;
    const std::vector<std::string> misfits = rigFileMisfits(shipped, loose);
    ASSERT_EQ(misfits.size(), 4u);
    for (int leg = 0; leg < 3; ++leg)
        EXPECT_EQ(misfits[leg], "servo " + std::to_string(leg + 1) +
                                    "'s play is 0.50 deg in the rig file, 1.90 deg on the twin");
    EXPECT_EQ(misfits[3],
              "the rig file has no ball damping measured; the twin's ball slows at 0.40 /s");
    EXPECT_TRUE(rigFileMisfits(commissionedRigFile(shipped, loose), loose).empty());

    // Within a sweep's scatter (0.15 deg, above) and a tenth of a millimetre's damping: no word.
    twin::TwinParams close;
    close.servoBacklashDeg = 0.75;
    close.rollingDampingPerS = 0.04;
    EXPECT_TRUE(rigFileMisfits(shipped, close).empty());
    config::RigConfig rolled = shipped;
    rolled.rollingDampingPerS = 0.1;
    const std::vector<std::string> damping = rigFileMisfits(rolled, loose);
    ASSERT_EQ(damping.size(), 4u);
    EXPECT_EQ(damping[3], "the ball's damping is 0.10 /s in the rig file, 0.40 /s on the twin");
}

TEST(Commission, ACameraWithoutFrameStampsFindsTheSameLatency) {
    twin::TwinParams slowCamera;
    slowCamera.cameraLatencyS = 0.120;
    Bench stamped(slowCamera, Camera::Stamped);
    Bench unstamped(slowCamera, Camera::Unstamped);
    const auto a = stamped.run({Step::Timing});
    const auto b = unstamped.run({Step::Timing});
    ASSERT_TRUE(a.succeeded() && b.succeeded()) << a.failure << b.failure;
    EXPECT_TRUE(a.timing->fromFrameTimestamps);
    EXPECT_FALSE(b.timing->fromFrameTimestamps);
    std::cout << "camera latency " << a.timing->cameraLatencyS << " s from stamps, "
              << b.timing->cameraLatencyS << " s without\n";
    EXPECT_NEAR(b.timing->cameraLatencyS, a.timing->cameraLatencyS, 0.010);
    EXPECT_NEAR(b.timing->endToEndS, a.timing->endToEndS, 0.005);
    EXPECT_NEAR(b.timing->cameraLatencyS, slowCamera.cameraLatencyS, 0.010);
}

TEST(Commission, NamesASwappedAndAReversedServoAndFixesTheRigFile) {
    twin::TwinParams miswired;
    miswired.servoChannels = {1, 0, 2};  // servos 1 and 2 swapped on the board
    miswired.servoReversed = {false, false, true};
    Bench bench(miswired);
    const auto refused = bench.run({Step::ServoCheck, Step::Level});
    ASSERT_TRUE(refused.servoCheck) << refused.failure;
    const auto& findings = refused.servoCheck->findings;
    auto has = [&](const std::string& text) {
        return std::find(findings.begin(), findings.end(), text) != findings.end();
    };
    EXPECT_TRUE(has("servo 2 is on channel 0 (the rig file puts servo 1 there)"));
    EXPECT_TRUE(has("servo 1 is on channel 1 (the rig file puts servo 2 there)"));
    EXPECT_TRUE(has("servo 3 turns the wrong way"));
    EXPECT_EQ(findings.size(), 3u);
    EXPECT_FALSE(refused.succeeded());  // not agreed to: the run stops there
    EXPECT_NE(refused.failure.find("agree"), std::string::npos);
    EXPECT_FALSE(refused.level);
    ASSERT_TRUE(refused.servoCheck->fixed);
    const config::RigConfig& fixed = *refused.servoCheck->fixed;
    EXPECT_EQ(fixed.servos[0].channel, 1);
    EXPECT_EQ(fixed.servos[1].channel, 0);
    EXPECT_EQ(fixed.servos[2].direction, -bench.rig.servos[2].direction);

    // Agreed: the rest runs on the corrected file, and the level comes out level.
    Bench again(miswired);
    const auto fixedRun = again.run({Step::ServoCheck, Step::Level}, true);
    ASSERT_TRUE(fixedRun.succeeded()) << fixedRun.failure;
    EXPECT_EQ(fixedRun.after.servos[0].channel, 1);
    EXPECT_LT(fixedRun.level->residualTiltDeg, 0.2);
}

TEST(Commission, AStepThatCannotSeeThePlateStopsAndWritesNothing) {
    Bench bench(twin::TwinParams{}, Camera::Capped);
    const auto report = bench.run({Step::Level});
    EXPECT_FALSE(report.succeeded());
    EXPECT_NE(report.failure.find("level: the camera cannot see the plate"), std::string::npos)
        << report.failure;
    const std::string dir = ballplate::testing::scratchPath("commission_unseen");
    std::filesystem::create_directories(dir);
    const std::string rigPath = dir + "/rig.json";
    std::filesystem::copy_file(config::findDataFile("calib/rig.json"), rigPath,
                               std::filesystem::copy_options::overwrite_existing);
    const std::string before = readSmallFile(rigPath, 1 << 20).text;
    EXPECT_THROW(writeCommissionFiles(report, rigPath, dir + "/twin.json"), config::ConfigError);
    EXPECT_EQ(readSmallFile(rigPath, 1 << 20).text, before);
    EXPECT_FALSE(std::filesystem::exists(dir + "/twin.json"));
    EXPECT_FALSE(std::filesystem::exists(rigPath + ".bak"));
}

TEST(Commission, ACameraUnpluggedMidRunEndsItWithThePlateCommandedLevel) {
    const config::RigConfig rig = shippedRig();
    const pipeline::TwinAssets assets = pipeline::loadTwinAssets();
    pipeline::TwinFeed feed(rig, twin::TwinParams{}, assets.board, assets.camera, 0.0);
    UnpluggedAfter camera(feed, 200);  // a few seconds into the map sweep
    PlateProbe probe(camera, feed.rig(), rig, assets.board, assets.camera, feed.levelReference());
    const auto report =
        commissionRig(probe, rig, {Step::Level, Step::ServoMaps}, feed.rig().health().roundTripS,
                      operatorOnTheTwin(feed, false));
    EXPECT_FALSE(report.succeeded());
    EXPECT_NE(report.failure.find("the camera stopped delivering frames"), std::string::npos)
        << report.failure;
    // The level command (of the trims found) went out after the failure: the PCA9685 holds it.
    feed.rig().advanceTo(feed.twin().timeS() + 0.1);
    const auto levelRad =
        kinematics::solveExactIk(rig.geometry, {}, rig.geometry.neutralHeightM).value().servoRad;
    const auto level = report.after.servoMap().pulsesUsFor(levelRad).value();
    for (int leg = 0; leg < 3; ++leg) {
        EXPECT_NEAR(feed.twin().registerPulsesUs()[leg], level[leg], feed.twin().pwm().tickUs())
            << "servo " << leg + 1;
    }
}

TEST(Commission, APlateThatDoesNotMoveIsNamedNotMeasured) {
    twin::TwinParams unplugged;
    unplugged.servoChannels = {5, 6, 7};  // the servos hang on channels nothing drives
    Bench bench(unplugged);
    const auto check = bench.run({Step::ServoCheck});
    EXPECT_FALSE(check.succeeded());
    ASSERT_TRUE(check.servoCheck);
    EXPECT_EQ(check.servoCheck->findings.front(),
              "channel 0 moves no servo (unplugged, or no power to the servos?)");
    EXPECT_FALSE(check.servoCheck->fixed);
    Bench timing(unplugged);
    const auto still = timing.run({Step::Timing});
    EXPECT_FALSE(still.succeeded());
    EXPECT_NE(still.failure.find("the plate did not move"), std::string::npos) << still.failure;
}

}  // namespace
// Both files are checked before either is written: a twin file that cannot be written leaves
// the rig file as it was, with no backup made.
TEST(Commission, AnUnwritableTwinFileLeavesTheRigFileUntouched) {
    namespace fs = std::filesystem;
    const fs::path folder = fs::path(ballplate::testing::scratchPath("ballplate_write"));
    fs::create_directories(folder);
    const fs::path rigCopy = folder / "rig.json";
    fs::copy_file(config::findDataFile("calib/rig.json"), rigCopy);
    const auto before = readSmallFile(rigCopy.string(), 1 << 20).text;
    CommissionReport report;
    report.before = report.after = config::loadRigConfig(rigCopy.string());
    report.after.servos[0].hornLevelDeg += 1.0;  // something to write
    try {
        writeCommissionFiles(report, rigCopy.string(),
                             (folder / "no" / "such" / "t.json").string());
        ADD_FAILURE() << "written";
    } catch (const config::ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot be written"), std::string::npos) << e.what();
    }
    EXPECT_EQ(readSmallFile(rigCopy.string(), 1 << 20).text, before);
    EXPECT_FALSE(fs::exists(folder / "rig.json.bak"));
    fs::remove_all(folder);
}

}  // namespace ballplate::commission
