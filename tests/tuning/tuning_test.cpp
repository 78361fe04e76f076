#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "../worse_parts.hpp"
#include "ballplate/commission/commissioning.hpp"
#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/tuning/clicked_step.hpp"
#include "ballplate/tuning/gain_tuner.hpp"
#include "ballplate/tuning/population_check.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"
#include "ballplate/twin/twin_population.hpp"

namespace ballplate::tuning {
namespace {

config::RigConfig shippedRig() {
    return config::loadRigConfig(config::findDataFile("calib/rig.json"));
}

// The last time the closed loop x'' = ω²(1 − x) − 2ζω·x' is outside ±5 % of 1, integrated
// step by step (RK4), independently of the closed form the design uses.
double integratedSettlingS(double zeta, double omega) {
    constexpr double dt = 1e-4;
    double x = 0.0, v = 0.0, last = 0.0;
    auto accel = [&](double px, double pv) {
        return omega * omega * (1.0 - px) - 2 * zeta * omega * pv;
    };
    for (double t = 0.0; t < 60.0 / omega; t += dt) {
        if (std::abs(x - 1.0) > 0.05)
            last = t;
        const double k1x = v, k1v = accel(x, v);
        const double k2x = v + 0.5 * dt * k1v, k2v = accel(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v);
        const double k3x = v + 0.5 * dt * k2v, k3v = accel(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v);
        const double k4x = v + dt * k3v, k4v = accel(x + dt * k3x, v + dt * k3v);
        x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    return last;
}

TEST(SecondOrderDesign, OvershootAndSettlingAgreeWithTheIntegratedLoop) {
    for (double overshoot : {1.0, 5.0, 10.0, 25.0}) {
        const double zeta = dampingRatioForOvershoot(overshoot);
        const SecondOrderDesign design = designForSettling(zeta, 1.2);
        EXPECT_NEAR(design.overshootPct(), overshoot, 1e-9);
        EXPECT_NEAR(design.settlingS(), 1.2, 1e-9);
        // One integration step of 0.1 ms and the design's own 1 ms grid bound the difference.
        EXPECT_NEAR(integratedSettlingS(zeta, design.naturalFrequencyRadPerS), 1.2, 0.002)
            << "overshoot " << overshoot;
    }
    EXPECT_DOUBLE_EQ(dampingRatioForOvershoot(0.0), 1.0);
    // The textbook value: 5 % overshoot is ζ ≈ 0.690.
    EXPECT_NEAR(dampingRatioForOvershoot(5.0), 0.690, 0.001);
}

TEST(SecondOrderDesign, GainsPlaceThePolesOfTheDoubleIntegrator) {
    const SecondOrderDesign design{0.8, 4.0};
    const control::PidGains g = design.gains(kRollingAccelerationMps2, 0.01);
    // s² + b·Kd·s + b·Kp must be s² + 2ζω·s + ω².
    EXPECT_NEAR(kRollingAccelerationMps2 * g.kpRadPerM, 16.0, 1e-9);
    EXPECT_NEAR(kRollingAccelerationMps2 * g.kdRadSPerM, 6.4, 1e-9);
    EXPECT_EQ(g.kiRadPerMS, 0.0);
}

// The tuner's runs keep the rig file's limit on the tilt from level: a rig limited to 12° is
// measured at no more than 12° in any test, though the default gains ask for more.
TEST(Tuning, ItsRunsKeepTheRigsTiltLimitFromLevel) {
    config::RigConfig rig = shippedRig();
    rig.tiltLimitRad = degToRad(12.0);
    const Performance p =
        measurePerformance(rig, twin::TwinParams{}, control::defaultControllerGains(), 1);
    EXPECT_LE(p.maxTiltDeg, 12.0 + 1e-9);
    EXPECT_GT(p.maxTiltDeg, 11.0);
}

TEST(Tuning, TheDefaultTwinGetsTheSettlingAndOvershootAsked) {
    TuneRequest request;
    request.settlingS = 1.2;
    request.overshootPct = 5.0;
    const TuneResult result = tuneController(shippedRig(), twin::TwinParams{}, request);
    ASSERT_TRUE(result.met) << result.refusal;
    for (const Performance* p : {&result.predicted, &result.measured}) {
        ASSERT_TRUE(p->stepSettlingS);
        // A settling time asked is a bound on the planned step (its time is mostly the plan's),
        // met within the tuner's 20 % tolerance.
        EXPECT_LE(*p->stepSettlingS, 1.2 * 1.2);
        EXPECT_FALSE(p->fell);
    }
    EXPECT_LE(result.measured.stepOvershootPct.value_or(0.0), 5.0);
    std::cout << "default twin, asked 1.2 s / 5 %: settles " << *result.measured.stepSettlingS
              << " s, overshoot " << result.measured.stepOvershootPct.value_or(0.0) << " %\n";
}

// Asked for the fastest within 3 % on the default twin, the tuner tries bolder moves (more of the
// tilt at a faster turn) on the gains it found, and serves the boldest that passes its check:
// the step an operator clicks at least 3 % sooner than the same gains' with the shipped moves
// there, the started step no later. With them the clicked 10 cm step (the target changed at four
// moments of a frame, seeds 1-5, the check's are 7-18) settles within 0.55 s on average on the
// default twin, and within 0.8 s under 100 ms latency and horns off by 1.5 deg, every run
// within 3 %. The shipped gains' clicked step is 0.62 s (motion_bench). Judged by the started
// step (the build before), the tuner stopped at 65 % of the tilt, where the clicked step is
// 0.552 s; asking for 3 % threw before the grid left out designs asking Kp over 50 deg/cm.
TEST(Tuning, TheDefaultTwinIsServedBolderMovesThatMeetTheStepTargets) {
    TuneRequest request;
    request.overshootPct = 3.0;
    const config::RigConfig rig = shippedRig();
    const TuneResult result = tuneController(rig, twin::TwinParams{}, request);
    ASSERT_TRUE(result.met) << result.refusal;
    const control::ControllerGains& bold = result.chosen.gains;
    EXPECT_GT(bold.moveTiltShare, control::kMoveTiltShare);
    control::ControllerGains shipped = bold;
    shipped.moveTiltShare = control::kMoveTiltShare;
    shipped.moveTiltPerLoopDelayRad = control::kMoveTiltPerLoopDelayRad;
    std::vector<std::uint64_t> checkSeeds;
    for (std::uint64_t seed = 7; seed <= 18; ++seed)
        checkSeeds.push_back(seed);
    const twin::TwinParams defaultTwin;
    const Performance shippedMoves = measureOverSeeds(rig, defaultTwin, shipped, checkSeeds);
    ASSERT_TRUE(shippedMoves.typicalStepSettlingS && result.measured.typicalStepSettlingS);
    EXPECT_LE(*result.measured.typicalStepSettlingS, *shippedMoves.typicalStepSettlingS);
    EXPECT_LE(result.measured.stepOvershootPct.value_or(100.0), 3.0);
    const ClickedStep shippedClicked = measureClickedStep(rig, defaultTwin, shipped, checkSeeds);
    const ClickedStep boldClicked = measureClickedStep(rig, defaultTwin, bold, checkSeeds);
    ASSERT_TRUE(shippedClicked.typicalSettlingS && boldClicked.typicalSettlingS);
    EXPECT_LE(*boldClicked.typicalSettlingS, 0.97 * *shippedClicked.typicalSettlingS);

    const std::vector<std::pair<testing::WorsePart, double>> variants = {
        {testing::kDefaultParts, 0.55}, {testing::kSlowCamera, 0.8}, {testing::kHornsOff, 0.8}};
    for (const auto& [part, mostS] : variants) {
        const auto& [name, worsen] = part;
        twin::TwinParams worse;
        worsen(worse);
        const ClickedStep clicked = measureClickedStep(rig, worse, bold, {1, 2, 3, 4, 5}, 4);
        ASSERT_TRUE(clicked.meanSettlingS) << name;
        EXPECT_LE(*clicked.meanSettlingS, mostS) << name;
        EXPECT_LE(clicked.overshootPct, 3.0) << name;
        EXPECT_FALSE(clicked.fell) << name;
        std::cout << name << ": clicked step " << *clicked.meanSettlingS << " s (worst "
                  << *clicked.settlingS << " s), " << clicked.meanOvershootPct << " % (worst "
                  << clicked.overshootPct << " %)\n";
    }
    std::cout << "bolder moves: " << 100.0 * bold.moveTiltShare << " % of the tilt, "
              << radToDeg(bold.moveTiltPerLoopDelayRad) << " deg per loop delay; clicked step "
              << *boldClicked.typicalSettlingS << " s on the check's median seed against "
              << *shippedClicked.typicalSettlingS << " s with the shipped moves\n";
}

TEST(Tuning, AFasterRequestThanTheRigCanMeetIsRefusedWithTheFastestFigures) {
    TuneRequest request;
    request.settlingS = 0.3;
    const TuneResult result = tuneController(shippedRig(), twin::TwinParams{}, request);
    EXPECT_FALSE(result.met);
    EXPECT_NE(result.refusal.find("fastest the twin reached"), std::string::npos) << result.refusal;
    ASSERT_TRUE(result.chosen.performance.stepSettlingS);
    EXPECT_GT(*result.chosen.performance.stepSettlingS, 1.2 * 0.3);
    EXPECT_LE(result.chosen.performance.stepOvershootPct.value_or(0.0), 5.0);
}

// A figure for the log, or -1 when there is none.
double bench(const std::optional<double>& figure) {
    return figure.value_or(-1.0);
}

struct OtherTwin {
    const char* name;
    twin::TwinParams params;
};

std::vector<OtherTwin> otherTwins() {
    twin::TwinParams slowCamera, slowServos, fastCamera;
    slowCamera.cameraLatencyS = 0.150;
    slowCamera.cameraFps = 15.0;
    slowServos.servoSpeedDegPerS = 200.0;
    slowServos.servoBacklashDeg = 1.5;
    fastCamera.cameraFps = 60.0;
    fastCamera.cameraLatencyS = 0.020;
    return {{"150 ms, 15 fps", slowCamera},
            {"200 deg/s, 1.5 deg play", slowServos},
            {"60 fps, 20 ms", fastCamera}};
}

// Gains tuned for another twin, judged on seeds neither the search nor its own check saw, with
// every test (planned and plain step, push, hold, circle, sequence): neither step typically
// slower than with the defaults (within 5 %), the push no slower, no ball dropped.
TEST(Tuning, GainsTunedForAnotherTwinAreNoSlowerThanTheDefaultsThereAndDropNothing) {
    const config::RigConfig rig = shippedRig();
    for (const auto& other : otherTwins()) {
        const RigVerdict v = judgeTuning(rig, other.params, false);
        ASSERT_TRUE(v.served()) << other.name << ": " << v.fastest.refusal;
        EXPECT_FALSE(v.tuned.fell) << other.name;
        EXPECT_FALSE(v.slowerThanDefaults()) << other.name;
        EXPECT_TRUE(v.tunerPasses()) << other.name;
        EXPECT_LE(v.fastest.measured.stepOvershootPct.value_or(0.0), 5.0) << other.name;
        // The push is what stiffer gains buy; they never recover from it slower.
        ASSERT_TRUE(v.tuned.pushSettlingS && v.defaults.pushSettlingS);
        EXPECT_LE(*v.tuned.pushSettlingS, 1.05 * *v.defaults.pushSettlingS) << other.name;
        std::cout << other.name << ": planned step " << bench(v.tuned.stepSettlingS) << " vs "
                  << bench(v.defaults.stepSettlingS) << " s, plain "
                  << bench(v.tuned.plainStepSettlingS) << " vs "
                  << bench(v.defaults.plainStepSettlingS) << " s, push "
                  << bench(v.tuned.pushSettlingS) << " vs " << bench(v.defaults.pushSettlingS)
                  << " s, hold " << bench(v.tuned.holdRmsMm) << " vs "
                  << bench(v.defaults.holdRmsMm) << " mm"
                  << (v.fastest.chosen.inUse ? " (the defaults kept)" : "") << "\n";
    }
}

// A slow camera on slow servos with play (170 ms, 83 fps, 192 deg/s, 1.8 deg): the default
// gains overshoot the planned step past the 5 % asked, and stiffer designs lose the ball to a
// push. Gains with moves gentler than the default 6 deg per loop delay are served (the defaults'
// own, which keep their plain step, where softer gains would lose it), and on the check's fresh
// noise they keep the overshoot asked and drop nothing.
TEST(Tuning, ASlowRigWithPlayIsServedWithGentlerMoves) {
    twin::TwinParams slowWithPlay;
    slowWithPlay.cameraLatencyS = 0.170;
    slowWithPlay.cameraFps = 83.0;
    slowWithPlay.servoSpeedDegPerS = 192.0;
    slowWithPlay.servoBacklashDeg = 1.8;
    const TuneResult r = tuneController(shippedRig(), slowWithPlay, TuneRequest{});
    ASSERT_TRUE(r.met) << r.refusal;
    EXPECT_GT(r.currentMeasured.stepOvershootPct.value_or(100.0), 5.0);
    EXPECT_LT(r.chosen.gains.moveTiltPerLoopDelayRad, control::kMoveTiltPerLoopDelayRad - 1e-9);
    EXPECT_LE(r.measured.stepOvershootPct.value_or(100.0), 5.0);
    EXPECT_FALSE(r.measured.fell);
    EXPECT_TRUE(r.measured.pathsRan);
    std::cout << "moves " << radToDeg(r.chosen.gains.moveTiltPerLoopDelayRad)
              << " deg per loop delay, Kp " << r.chosen.gains.x.kpDegPerCm() << ", planned step "
              << bench(r.measured.stepSettlingS) << " s (defaults "
              << bench(r.currentMeasured.stepSettlingS) << " s, "
              << bench(r.currentMeasured.stepOvershootPct) << " %)\n";
}

// A drawn rig (127 ms, 56 fps, 0.8° play; seed 2029's 18th) with the shipped rig file: the
// defaults' planned step overshoots 4.7 % on the median seed of the check and 5.4 % on its worst.
// They set the bar, and nothing the search found is no slower, so they are kept (by the worst
// seed they set none, and a design 8 % slower on the held-out seeds was served).
TEST(Tuning, GainsInUseThatTypicallyKeepTheOvershootAreTheBar) {
    const twin::TwinParams rig17 = twin::drawTwins(18, 2029)[17];
    const RigVerdict v = judgeTuning(shippedRig(), rig17, false);
    ASSERT_TRUE(v.served()) << v.fastest.refusal;
    EXPECT_GT(v.fastest.currentMeasured.stepOvershootPct.value_or(0.0), 5.0);
    EXPECT_LE(v.fastest.currentMeasured.typicalStepOvershootPct.value_or(100.0), 5.0);
    EXPECT_TRUE(v.tunerPasses());
    EXPECT_LE(v.tuned.typicalStepSettlingS.value_or(99.0),
              1.05 * v.defaults.typicalStepSettlingS.value_or(0.0));
    std::cout << (v.fastest.chosen.inUse ? "kept" : "tuned") << ": planned "
              << bench(v.tuned.typicalStepSettlingS) << " s (defaults "
              << bench(v.defaults.typicalStepSettlingS) << " s)\n";
}

// On a rig whose defaults overshoot the planned step past 5 % on the check's median seed: the
// defaults themselves are served with gentler moves, which keep their plain step on the held-out
// seeds, and the rig passes. Prints the moves and both steps beside the defaults'.
void expectTheDefaultsServeWithGentlerMoves(const RigVerdict& v) {
    const control::ControllerGains defaults = control::defaultControllerGains();
    EXPECT_GT(v.fastest.currentMeasured.typicalStepOvershootPct.value_or(0.0), 5.0);
    EXPECT_DOUBLE_EQ(v.fastest.chosen.gains.x.kpDegPerCm(), defaults.x.kpDegPerCm());
    EXPECT_LT(v.fastest.chosen.gains.moveTiltPerLoopDelayRad,
              defaults.moveTiltPerLoopDelayRad - 1e-9);
    EXPECT_LE(v.tuned.typicalPlainStepSettlingS.value_or(99.0),
              1.05 * v.defaults.typicalPlainStepSettlingS.value_or(0.0));
    EXPECT_TRUE(v.tunerPasses());
    std::cout << "moves " << radToDeg(v.fastest.chosen.gains.moveTiltPerLoopDelayRad)
              << " deg per loop delay: planned " << bench(v.tuned.typicalStepSettlingS)
              << " s (defaults " << bench(v.defaults.typicalStepSettlingS) << " s), plain "
              << bench(v.tuned.typicalPlainStepSettlingS) << " s (defaults "
              << bench(v.defaults.typicalPlainStepSettlingS) << " s)\n";
}

// A drawn rig (126 ms, 38 fps, 1.9° play; seed 2029's fifth) with the shipped rig file: the
// defaults' planned step overshoots (5.3 % on the median seed) but their plain one does not, and
// every design that keeps the planned step within 5 % is slower on the plain step (1.46 against
// 1.23 s on the held-out seeds for the first). The defaults with gentler moves keep their own
// plain step and, on the median seed with a point in hand, the overshoot, losing less of the
// planned step on the median seed than that design loses of the plain step there, and no seed's
// planned step is later than the defaults leave it, so they serve.
TEST(Tuning, ThePlainStepsSpeedIsKeptByTheGainsInUseWithGentlerMoves) {
    const RigVerdict v = judgeTuning(shippedRig(), twin::drawTwins(5, 2029)[4], false);
    ASSERT_TRUE(v.served()) << v.fastest.refusal;
    expectTheDefaultsServeWithGentlerMoves(v);
    EXPECT_LE(v.fastest.measured.typicalStepOvershootPct.value_or(100.0), 4.0);
}

// A drawn rig (139 ms, 21 fps, 1.5° play; seed 2033's 16th) with the shipped rig file: the
// defaults' planned step overshoots 5.3 % on the check's median seed, and the first design that
// keeps it is 40 % slower on the plain step typically (2.04 against 1.46 s), though quicker on
// one check seed where the defaults' plain step took 5.5 s. Weighed on the median seed, the
// defaults with gentler moves lose less of the planned step than that design loses of the plain
// one, so they serve and the plain step keeps its speed (by the worst seeds, the design served).
TEST(Tuning, GentlerGainsInUseAreWeighedOnTheMedianSeedNotOnOneSlowPlainSeed) {
    const RigVerdict v = judgeTuning(shippedRig(), twin::drawTwins(16, 2033)[15], false);
    ASSERT_TRUE(v.served()) << v.fastest.refusal;
    expectTheDefaultsServeWithGentlerMoves(v);
    EXPECT_LT(v.tuned.typicalStepSettlingS.value_or(99.0),
              v.defaults.typicalStepSettlingS.value_or(0.0));
}

// A drawn rig (107 ms, 22 fps, 0.1° play; seed 2033's seventh) with the shipped rig file: the
// defaults' planned step overshoots 5.05 % on the check's median seed, and the first design that
// keeps it is slower on the plain step (2.2 against 1.24 s). The defaults with 4° moves keep the
// overshoot on every check seed (4.8 % at worst), as a new design must, though not with the
// point in hand on the median one (4.3 %): they serve, and the plain step keeps its speed.
TEST(Tuning, GentlerGainsInUseThatKeepTheOvershootOnEverySeedServe) {
    const RigVerdict v = judgeTuning(shippedRig(), twin::drawTwins(7, 2033)[6], false);
    ASSERT_TRUE(v.served()) << v.fastest.refusal;
    expectTheDefaultsServeWithGentlerMoves(v);
    EXPECT_LE(v.fastest.measured.stepOvershootPct.value_or(100.0), 5.0);
    EXPECT_GT(v.fastest.measured.typicalStepOvershootPct.value_or(0.0), 4.0);
}

// A drawn rig (179 ms, 94 fps, 167 deg/s servos; seed 2033's tenth) with the shipped rig file:
// pushed at the centre, the defaults' commands turn faster than the servos follow, the loop
// rings and the ball leaves on every held-out seed, while their steps are as quick as any
// design's. The defaults paced to the servos keep the ball (with gentler moves, which keep the
// planned step's overshoot): they serve, no slower than the defaults on either step.
TEST(Tuning, GainsInUseThatDropTheBallOnSlowServosArePacedToThem) {
    const twin::TwinParams twin = twin::drawTwins(10, 2033)[9];
    const RigVerdict v = judgeTuning(shippedRig(), twin, false);
    ASSERT_TRUE(v.served()) << v.fastest.refusal;
    EXPECT_TRUE(v.defaults.fell);
    EXPECT_TRUE(v.tunerPasses());
    const control::ControllerGains& chosen = v.fastest.chosen.gains;
    ASSERT_TRUE(chosen.tiltRateLimitRadPerS);
    EXPECT_NEAR(radToDeg(*chosen.tiltRateLimitRadPerS), twin.servoSpeedDegPerS, 1e-9);
    EXPECT_EQ(chosen.x, control::defaultControllerGains().x);
    std::cout << "paced to " << twin.servoSpeedDegPerS << " deg/s, moves "
              << radToDeg(chosen.moveTiltPerLoopDelayRad) << " deg per loop delay: planned "
              << v.tuned.typicalStepSettlingS.value_or(-1) << " s (defaults "
              << v.defaults.typicalStepSettlingS.value_or(-1) << "), plain "
              << v.tuned.typicalPlainStepSettlingS.value_or(-1) << " s (defaults "
              << v.defaults.typicalPlainStepSettlingS.value_or(-1) << ")\n";
}

// A drawn rig (152 ms, 48 fps, 383 deg/s; seed 2031's third) with the shipped rig file: the
// defaults' planned step grazes the 5 mm band (4.7 % overshoot on the median held-out seed, 5.5 %
// on the check's), so it settles at the first pass on some seeds and at the swing back on
// others. Predicting two thirds of their 30 ms delay, the same gains overshoot under 5 % on every
// seed and settle sooner: they serve, where gentler moves (4 deg, 7 % slower) served before, and
// never the gentler ones (bolder moves, tried next, do not pass the check here: the shipped
// moves stay).
TEST(Tuning, GainsInUseWhosePlannedStepGrazesTheBandPredictAShorterDelay) {
    const twin::TwinParams twin = twin::drawTwins(20, 2031)[2];
    const RigVerdict v = judgeTuning(shippedRig(), twin, false);
    ASSERT_TRUE(v.served()) << v.fastest.refusal;
    EXPECT_TRUE(v.tunerPasses());
    const control::ControllerGains& chosen = v.fastest.chosen.gains;
    const control::ControllerGains defaults = control::defaultControllerGains();
    EXPECT_EQ(chosen.x, defaults.x);
    EXPECT_GE(chosen.moveTiltPerLoopDelayRad, defaults.moveTiltPerLoopDelayRad);
    EXPECT_GE(chosen.moveTiltShare, defaults.moveTiltShare);
    EXPECT_NEAR(chosen.estimator.actuationDelayS, defaults.estimator.actuationDelayS * 2.0 / 3.0,
                1e-12);
    ASSERT_TRUE(v.tuned.typicalStepSettlingS && v.defaults.typicalStepSettlingS);
    EXPECT_LE(*v.tuned.typicalStepSettlingS, *v.defaults.typicalStepSettlingS);
    EXPECT_LE(v.tuned.stepOvershootPct.value_or(100.0), 5.0);
    std::cout << "predicting " << chosen.estimator.actuationDelayS * 1e3 << " ms, moves "
              << 100.0 * chosen.moveTiltShare << " % of the tilt: planned "
              << *v.tuned.typicalStepSettlingS << " s (defaults "
              << *v.defaults.typicalStepSettlingS << "), plain "
              << v.tuned.typicalPlainStepSettlingS.value_or(-1) << " s (defaults "
              << v.defaults.typicalPlainStepSettlingS.value_or(-1) << ")\n";
}

// The population the issue names (latency 20-180 ms, 15-120 fps, 150-600 deg/s, play 0-2 deg,
// band 2-12 us, trims +-1.5 deg, damping 0.1-0.6 /s, one servo's scale +-4 %), drawn with a
// seed the bench does not use: tuned as fast as it goes, gains no slower than the defaults
// there that drop the ball nowhere, on held-out noise. All four pass; two (17 fps with 1.2° of
// play, 174 ms with 1.7°) are served moves gentler than the default 6° per loop delay, as it
// prints (the bench's populations: docs/tuning.md). The test names each rig that fails.
TEST(Tuning, ServesRigsDrawnFromThePopulation) {
    const config::RigConfig rig = shippedRig();
    int passes = 0, count = 0;
    for (const auto& twin : twin::drawTwins(4, 7)) {
        const RigVerdict v = judgeTuning(rig, twin, false);
        ++count;
        passes += v.tunerPasses();
        std::cout << twin::describeDrawnTwin(twin) << ": moves "
                  << radToDeg(v.fastest.chosen.gains.moveTiltPerLoopDelayRad)
                  << " deg per loop delay\n";
        if (!v.tunerPasses())
            std::cout << twin::describeDrawnTwin(twin) << ": "
                      << (v.served() ? (v.tunedDropped() ? "dropped" : "slower")
                                     : v.fastest.refusal)
                      << "\n";
        if (v.served()) {
            EXPECT_FALSE(v.tunedDropped()) << twin::describeDrawnTwin(twin);
        }
    }
    std::cout << passes << " of " << count << " drawn rigs served\n";
    EXPECT_EQ(passes, 4);
}

// The default gains settle the planned step within 8 s and drop the ball nowhere (step, circle,
// sequence) on at least 90 % of 20 rigs drawn from the population.
TEST(Tuning, TheDefaultGainsSurviveNineInTenDrawnRigs) {
    const config::RigConfig rig = shippedRig();
    const Tests stepAndPaths{true, false, false, false, true};
    int survive = 0;
    const auto twins = twin::drawTwins(20, 11);
    for (const auto& twin : twins) {
        const Performance p = measureOverSeeds(rig, twin, control::defaultControllerGains(),
                                               {101, 102}, stepAndPaths, 16.0);
        const bool ok = p.stepSettlingS && *p.stepSettlingS <= 8.0 && !p.fell;
        survive += ok;
        if (!ok)
            std::cout << "defaults fail on " << twin::describeDrawnTwin(twin) << "\n";
    }
    std::cout << survive << " of " << twins.size() << " drawn rigs\n";
    EXPECT_GE(survive, 18);
}

// With the rig file commissioning writes (each servo's play as its sweep finds it, the ball's
// damping as its rolls do), the pulse planner takes up the play on reversals and the estimator
// the ball's own slowing: on ten drawn rigs the default gains settle the step and hold the ball
// closer than with the shipped file (tuning_bench --defaults has the figures over larger draws).
// The bar is a fifth closer, and no rig dropped or unsettled.
TEST(Tuning, TheRigFileCommissioningWritesHoldsDrawnRigsCloser) {
    const config::RigConfig shipped = shippedRig();
    const Tests stepAndHold{true, false, true, false, false};
    double shippedHoldMm = 0.0, commissionedHoldMm = 0.0;
    const auto twins = twin::drawTwins(10, 11);
    for (const auto& twin : twins) {
        const auto measure = [&](const config::RigConfig& file) {
            return measureOverSeeds(file, twin, control::defaultControllerGains(), {101, 102},
                                    stepAndHold, 8.0);
        };
        const Performance before = measure(shipped);
        const Performance after = measure(commission::commissionedRigFile(shipped, twin));
        std::cout << twin::describeDrawnTwin(twin) << ": hold " << before.holdRmsMm.value_or(-1)
                  << " -> " << after.holdRmsMm.value_or(-1) << " mm\n";
        EXPECT_FALSE(after.fell) << twin::describeDrawnTwin(twin);
        EXPECT_TRUE(after.stepSettlingS) << twin::describeDrawnTwin(twin);
        ASSERT_TRUE(before.holdRmsMm && after.holdRmsMm);
        shippedHoldMm += *before.holdRmsMm / twins.size();
        commissionedHoldMm += *after.holdRmsMm / twins.size();
    }
    std::cout << "mean hold " << shippedHoldMm << " mm with the shipped file, "
              << commissionedHoldMm << " mm with the commissioned one\n";
    EXPECT_LT(commissionedHoldMm, 0.8 * shippedHoldMm);
}

TEST(RigVerdict, TwiceTheHeldOutSeedsBeginWithTheVerdictsOwn) {
    const std::vector<std::uint64_t> six = heldOutSeeds();
    const std::vector<std::uint64_t> twelve = heldOutSeeds(12);
    EXPECT_EQ(six, (std::vector<std::uint64_t>{101, 102, 103, 104, 105, 106}));
    ASSERT_EQ(twelve.size(), 12u);
    EXPECT_TRUE(std::equal(six.begin(), six.end(), twelve.begin()));
    EXPECT_EQ(twelve.back(), 112u);
}

// Each step is held to the defaults' time where the defaults typically (on the median seed)
// keep that step within the 5 % asked: defaults that overshoot the planned step (6 %) but not
// the plain one (2 %) still bar a plain step half as slow again, and no planned step; a worst
// seed past 5 % lifts no bar.
TEST(RigVerdict, EachStepIsHeldToTheDefaultsWhereTheyKeepItsOvershoot) {
    RigVerdict v;
    v.fastest.met = true;
    v.defaults.stepSettlingS = v.defaults.typicalStepSettlingS = 0.8;
    v.defaults.stepOvershootPct = v.defaults.typicalStepOvershootPct = 6.0;
    v.defaults.plainStepSettlingS = v.defaults.typicalPlainStepSettlingS = 1.0;
    v.defaults.plainStepOvershootPct = 8.0;  // one seed past the request: still a bar
    v.defaults.typicalPlainStepOvershootPct = 2.0;
    v.tuned = v.defaults;
    v.tuned.stepSettlingS = v.tuned.typicalStepSettlingS = 1.0;  // 25 % slower: no bar
    v.tuned.stepOvershootPct = 4.0;
    EXPECT_FALSE(v.slowerThanDefaults());
    EXPECT_TRUE(v.tunerPasses());
    v.tuned.plainStepSettlingS = v.tuned.typicalPlainStepSettlingS = 1.04;  // within 5 %
    EXPECT_FALSE(v.slowerThanDefaults());
    v.tuned.plainStepSettlingS = v.tuned.typicalPlainStepSettlingS = 1.5;
    EXPECT_TRUE(v.slowerThanDefaults());
    EXPECT_TRUE(v.slowerOnItsWorstSeed());
    EXPECT_FALSE(v.tunerPasses());
    v.tuned.typicalPlainStepSettlingS = 1.0;  // slower on its worst seed alone
    EXPECT_FALSE(v.slowerThanDefaults());
    EXPECT_TRUE(v.slowerOnItsWorstSeed());
    v.defaults.typicalPlainStepOvershootPct = 7.0;  // the plain step too is quicker only by
                                                    // overshooting
    EXPECT_FALSE(v.slowerThanDefaults());
    EXPECT_FALSE(v.slowerOnItsWorstSeed());
}

TEST(Tuning, ProgressRunsToTheEndAndCanCancel) {
    TuneRequest request;
    request.settlingS = 1.5;
    double last = 0.0;
    bool monotonic = true;
    tuneController(shippedRig(), twin::TwinParams{}, request, [&](double f) {
        monotonic = monotonic && f >= last;
        last = f;
        return true;
    });
    EXPECT_TRUE(monotonic);
    EXPECT_DOUBLE_EQ(last, 1.0);
    int calls = 0;
    EXPECT_THROW(tuneController(shippedRig(), twin::TwinParams{}, request,
                                [&](double) { return ++calls < 3; }),
                 TuneCancelled);
}

TEST(Tuning, BadRequestsAreRefusedBeforeAnyRun) {
    TuneRequest request;
    request.settlingS = 0.05;
    EXPECT_THROW(tuneController(shippedRig(), twin::TwinParams{}, request), std::invalid_argument);
    request = {};
    request.overshootPct = -1.0;
    EXPECT_NE(request.validate(), "");
    request.overshootPct = std::nan("");
    EXPECT_NE(request.validate(), "");
}

TEST(TwinFile, RoundTripsAndNamesWhatIsWrong) {
    twin::TwinParams p;
    p.cameraFps = 15.0;
    p.servoTrimErrorDeg = {1.5, -1.0, 0.8};
    const twin::TwinParams back = twin::parseTwinParams(twin::twinParamsJson(p), "file.json");
    EXPECT_EQ(back.cameraFps, 15.0);
    EXPECT_EQ(back.servoTrimErrorDeg[1], -1.0);
    EXPECT_EQ(back.servoSpeedDegPerS, p.servoSpeedDegPerS);
    auto problemOf = [](const char* text) {
        try {
            twin::parseTwinParams(config::parseJsonText(text, "twin.json"), "twin.json");
        } catch (const config::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(problemOf(R"({"schema_version": 1, "twin": {"camera_fsp": 15}})").find("camera_fsp"),
              std::string::npos);
    EXPECT_NE(problemOf(R"({"twin": {}})").find("schema_version"), std::string::npos);
    EXPECT_NE(problemOf(R"({"schema_version": 1, "twin": {"camera_fps": -3}})").find("camera_fps"),
              std::string::npos);
    EXPECT_NE(problemOf(R"({"schema_version": 1})").find("twin"), std::string::npos);
}

// Pacing to a twin's servos sets their speed as the limit, keeps a slower limit the gains have
// and moves nothing else; the designs and the defaults carry none of their own.
TEST(Tuning, PacingToTheServosKeepsASlowerLimitAndMovesNothingElse) {
    twin::TwinParams slow;
    slow.servoSpeedDegPerS = 160.0;
    EXPECT_FALSE(modelledGains(slow, designForSettling(0.69, 1.0)).tiltRateLimitRadPerS);
    EXPECT_FALSE(control::defaultControllerGains().tiltRateLimitRadPerS);
    const control::ControllerGains paced = pacedForServos(control::defaultControllerGains(), slow);
    ASSERT_TRUE(paced.tiltRateLimitRadPerS);
    EXPECT_NEAR(radToDeg(*paced.tiltRateLimitRadPerS), 160.0, 1e-9);
    control::ControllerGains unpaced = paced;
    unpaced.tiltRateLimitRadPerS.reset();
    EXPECT_EQ(unpaced, control::defaultControllerGains());
    control::ControllerGains gentle = control::defaultControllerGains();
    gentle.tiltRateLimitRadPerS = degToRad(100.0);
    EXPECT_NEAR(radToDeg(*pacedForServos(gentle, slow).tiltRateLimitRadPerS), 100.0, 1e-9);
}

// The shorter prediction is two thirds of the delay (20 ms for the defaults' 30) and changes
// nothing else; the result is still a valid set of gains.
TEST(Tuning, AShorterPredictionChangesTheDelayAlone) {
    const control::ControllerGains defaults = control::defaultControllerGains();
    const control::ControllerGains shorter = withShorterPrediction(defaults);
    EXPECT_NEAR(shorter.estimator.actuationDelayS, 0.020, 1e-12);
    control::ControllerGains restored = shorter;
    restored.estimator.actuationDelayS = defaults.estimator.actuationDelayS;
    EXPECT_EQ(restored, defaults);
    EXPECT_EQ(shorter.validate(), "");
}

TEST(ControllerGains, ThePredictionDelayIsChecked) {
    control::ControllerGains g = control::defaultControllerGains();
    EXPECT_EQ(g.validate(), "");
    g.estimator.actuationDelayS = 0.6;
    EXPECT_NE(g.validate(), "");
    g.estimator.actuationDelayS = 0.03;
    g.estimator.accelerationNoiseMps2 = std::nan("");
    EXPECT_NE(g.validate(), "");
}

}  // namespace
}  // namespace ballplate::tuning
