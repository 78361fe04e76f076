#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "../test_paths.hpp"
#include "../worse_parts.hpp"
#include "ballplate/commission/commissioning.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"
#include "ballplate/twin/twin_population.hpp"

namespace ballplate::twin {
namespace {

class ClosedLoop : public ::testing::Test {
  protected:
    config::RigConfig rig = config::loadRigConfig(testing::sourcePath("calib/rig.json"));

    RunMetrics run(const Scenario& scenario,
                   const control::ControllerGains& gains = control::defaultControllerGains()) {
        last = runClosedLoop(rig, scenario, gains);
        return computeMetrics(last, scenario);
    }
    SimRun last;
};

// The rig file's tilt limit bounds the plate's tilt from level in every direction: a 12° rig
// stepping the ball along the diagonal, planned and plain, never commands past 12° (the
// diagonal is where a limit per axis let 17° through).
TEST_F(ClosedLoop, NoCommandIsPastTheRigsTiltLimitFromLevel) {
    rig.tiltLimitRad = degToRad(12.0);
    for (bool planned : {true, false}) {
        Scenario step = builtinScenario("step");
        step.initialBall = {0.09, 0.09, 0.0, 0.0};
        step.plannedMoves = planned;
        const RunMetrics m = run(step);
        EXPECT_LE(m.maxTiltDeg, 12.0 + 1e-9) << (planned ? "planned" : "plain");
        // The plain step asks for more than the limit gives, so the limit is what bounds it; a
        // planned move asks for half the limit and the feedback adds to it.
        EXPECT_GT(m.maxTiltDeg, planned ? 6.0 : 11.0) << (planned ? "planned" : "plain");
    }
}

// The foundation issue's acceptance: a 10 cm step with the default gains and the twin's default
// defaults settles to ±5 mm within 1.5 s, overshoots at most 10 % and holds under 1 mm RMS.
// Five seeds, so one lucky noise sequence cannot pass it.
TEST_F(ClosedLoop, TenCentimetreStepSettlesFastAndHoldsUnderAMillimetre) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        Scenario step = builtinScenario("step");
        step.seed = seed;
        const RunMetrics m = run(step);
        ASSERT_FALSE(m.fell) << "seed " << seed;
        ASSERT_TRUE(m.settlingS.has_value()) << "seed " << seed;
        EXPECT_LE(*m.settlingS, 1.5) << "seed " << seed;
        EXPECT_LE(m.overshootPct.value(), 10.0) << "seed " << seed;
        EXPECT_LT(m.rmsMm.value(), 1.0) << "seed " << seed;
        EXPECT_EQ(last.ikFailures, 0);
    }
}

TEST_F(ClosedLoop, ThesisHandTunedGainsAreVisiblySlower) {
    const Scenario step = builtinScenario("step");
    const RunMetrics fast = run(step);
    const RunMetrics thesis = run(step, control::thesisControllerGains());
    EXPECT_FALSE(thesis.fell);
    // Not settled within the 8 s run at all, or at least three times slower.
    if (thesis.settlingS) {
        EXPECT_GT(*thesis.settlingS, 3.0 * *fast.settlingS);
    }
    EXPECT_GT(thesis.overshootPct.value(), fast.overshootPct.value());
}

TEST_F(ClosedLoop, PushIsRejectedWithoutLosingTheBall) {
    const RunMetrics m = run(builtinScenario("push"));
    EXPECT_FALSE(m.fell);
    ASSERT_TRUE(m.settlingS.has_value());
    EXPECT_LT(*m.settlingS, 3.0);
    EXPECT_LT(m.rmsMm.value(), 1.0);
    EXPECT_FALSE(m.overshootPct.has_value());  // a push is no setpoint step
}

TEST_F(ClosedLoop, CircleAndFigureEightAreTrackedAfterTheFirstLap) {
    EXPECT_LT(run(builtinScenario("circle")).rmsMm.value(), 2.5);
    EXPECT_LT(run(builtinScenario("figure8")).rmsMm.value(), 2.5);
}

// The loops take a path where the estimator predicts the ball, so the ball does not trail it by
// the prediction delay: an 8 cm circle in 4 s within 1.5 mm RMS after its first lap (3.8 mm
// when the path was taken at the current instant), a 7 cm figure-eight in 8 s within 1.0 mm
// (1.7 before). Three seeds each.
TEST_F(ClosedLoop, FastPathsAreFollowedWithoutLag) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        Scenario circle = builtinScenario("fast-circle");
        circle.seed = seed;
        EXPECT_LT(run(circle).rmsMm.value(), 1.5) << "seed " << seed;
        Scenario eight = builtinScenario("figure8");
        eight.seed = seed;
        EXPECT_LT(run(eight).rmsMm.value(), 1.0) << "seed " << seed;
    }
}

// The motion issue's target for the 10 cm step: a planned move settles within 5 mm in 0.7 s
// with at most 3 % overshoot (the physical limit at the 20° limit is 0.45 s before any servo
// slew), sooner than the plain step and with a gentler plate, on five seeds.
TEST_F(ClosedLoop, APlannedMoveSettlesTheStepSoonerThanAPlainStep) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        Scenario planned = builtinScenario("step");
        planned.seed = seed;
        ASSERT_TRUE(planned.plannedMoves);
        Scenario plain = planned;
        plain.plannedMoves = false;
        const RunMetrics p = run(planned);
        const RunMetrics s = run(plain);
        ASSERT_TRUE(p.settlingS && s.settlingS) << "seed " << seed;
        EXPECT_LE(*p.settlingS, 0.7) << "seed " << seed;
        EXPECT_LT(*p.settlingS, *s.settlingS - 0.1) << "seed " << seed;
        EXPECT_LE(p.overshootPct.value(), 3.0) << "seed " << seed;
        EXPECT_LT(p.maxTiltDeg, s.maxTiltDeg) << "seed " << seed;
    }
}

// Worse parts than the defaults (100 ms of camera latency, 1° of gear play, horns off by
// ±1.5°): the planned step still settles within 1.2 s, and no move, path or sequence drops the
// ball.
TEST_F(ClosedLoop, WorsePartsStillSettleTheStepAndDropNothing) {
    for (const auto& [name, worsen] :
         {testing::kSlowCamera, testing::kGearPlay, testing::kHornsOff}) {
        Scenario step = builtinScenario("step");
        worsen(step.twin);
        const RunMetrics m = run(step);
        ASSERT_TRUE(m.settlingS) << name;
        EXPECT_LE(*m.settlingS, 1.2) << name;
        EXPECT_FALSE(m.fell) << name;
        for (const char* other : {"fast-circle", "figure8", "sequence"}) {
            Scenario s = builtinScenario(other);
            worsen(s.twin);
            EXPECT_FALSE(run(s).fell) << name << ", " << other;
        }
    }
}

// The operator's step, from a ball the controller has held 10 cm out for 3 s (so the plate's
// offset is learnt and the ball is still): the planned move settles within 0.8 s with 100 ms of
// camera latency and with horns off by ±1.5° (0.69 and 0.61 s over seeds 1–5, against 0.78 and
// 1.00 s when the controller starts with the move), and within 0.62 s on the default twin (0.59),
// each within 3 % overshoot.
TEST_F(ClosedLoop, AStepFromAHeldBallSettlesWithinTheTargetsOnWorseParts) {
    const std::vector<std::pair<testing::WorsePart, double>> variants = {
        {testing::kDefaultParts, 0.62}, {testing::kSlowCamera, 0.8}, {testing::kHornsOff, 0.8}};
    for (const auto& [part, mostS] : variants) {
        const auto& [name, worsen] = part;
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            Scenario step = builtinScenario("held-step");
            worsen(step.twin);
            step.seed = seed;
            const RunMetrics m = run(step);
            ASSERT_TRUE(m.settlingS) << name << ", seed " << seed;
            EXPECT_LE(*m.settlingS, mostS) << name << ", seed " << seed;
            EXPECT_LE(m.overshootPct.value(), 3.0) << name << ", seed " << seed;
        }
    }
}

// Horns off by ±1.5° leave the level plate 1.5° off in β and 0.8° in α. The camera sees that at
// the first frame, so the controller starts with the offset known, and the step started with
// the controller settles within 0.9 s (0.75–0.88 s over seeds 1–5, where learning the offset
// during the move took 1.00 s on average).
TEST_F(ClosedLoop, APlateSeenOffLevelAtTheStartIsNotLearntDuringTheMove) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        Scenario step = builtinScenario("step");
        step.twin.servoTrimErrorDeg = {1.5, -1.5, 1.5};
        step.seed = seed;
        const RunMetrics m = run(step);
        ASSERT_TRUE(m.settlingS) << "seed " << seed;
        EXPECT_LE(*m.settlingS, 0.9) << "seed " << seed;
        EXPECT_LE(m.overshootPct.value(), 3.0) << "seed " << seed;
    }
}

// Four targets 13–16 cm apart (the first 8 cm from the start) with 2 s dwells and a 1.5 cm
// tolerance: each is reached within 1.2 s of the previous dwell ending, on three seeds.
TEST_F(ClosedLoop, ASequenceReachesEachTargetSoonAfterThePreviousDwell) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        Scenario s = builtinScenario("sequence");
        ASSERT_EQ(s.sequence.size(), 4u);
        s.seed = seed;
        run(s);
        ASSERT_FALSE(last.fellAtS) << "seed " << seed;
        ASSERT_TRUE(last.sequenceFinished) << "seed " << seed;
        for (std::size_t i = 0; i < last.sequence.size(); ++i) {
            const auto& r = last.sequence[i];
            ASSERT_TRUE(r.enteredS && r.doneS) << "seed " << seed << " target " << i + 1;
            EXPECT_LE(*r.enteredS - r.startS, 1.2) << "seed " << seed << " target " << i + 1;
            EXPECT_NEAR(*r.doneS - *r.enteredS, 2.0, 0.04);  // one frame past the dwell
        }
    }
}

TEST_F(ClosedLoop, WithoutControlAPushedBallRollsOffAndTheRunSaysSo) {
    Scenario push = builtinScenario("push");
    push.pushes[0].dvxMps = 0.5;
    push.pushes[0].dvyMps = 0.0;
    const control::PidGains off{0.0, 0.0, 0.0, 0.0};
    const RunMetrics m = run(push, {off, off, false, {}});
    ASSERT_TRUE(m.fell);
    // Rolling freely at 0.5 m/s from the centre, the edge (15 cm) is 0.3 s away.
    EXPECT_NEAR(*m.fellAtS, 1.0 + 0.15 / 0.5, 0.03);
}

TEST(CameraFrames, AreTakenAtTheCameraRateWithNoBallOnceItFell) {
    SimRun run;
    for (int k = 0; k <= 100; ++k) {  // 0 to 1 s, every 10 ms
        SimSample sample;
        sample.timeS = k * 0.01;
        run.samples.push_back(sample);
    }
    run.fellAtS = 0.5;
    const auto frames = cameraFrames(run, 30.0);
    ASSERT_EQ(frames.size(), 31u);  // 0 to 1 s at 30 fps, frame 0 included
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const double t = k / 30.0;
        // The newest sample not after the exposure, less than one sample period before it.
        EXPECT_LE(frames[k].sample->timeS, t + 1e-9);
        EXPECT_GT(frames[k].sample->timeS, t - 0.01 - 1e-9);
        EXPECT_EQ(frames[k].ballOnPlate, frames[k].sample->timeS < 0.5) << k;
    }
    EXPECT_TRUE(cameraFrames(SimRun{}, 30.0).empty());
}

TEST_F(ClosedLoop, EveryPulseSentIsFiniteAndInsideTheServoRange) {
    for (const char* name : {"step", "push", "figure8"}) {
        run(builtinScenario(name));
        for (const auto& sample : last.samples) {
            for (int leg = 0; leg < 3; ++leg) {
                ASSERT_TRUE(std::isfinite(sample.pulsesUs[leg]));
                ASSERT_GE(sample.pulsesUs[leg], rig.servos[leg].pulseMinUs);
                ASSERT_LE(sample.pulsesUs[leg], rig.servos[leg].pulseMaxUs);
            }
        }
    }
}

// The planner trusts rig.json's play, dead band and trims; a rig that differs must still hold.
TEST_F(ClosedLoop, HoldsWhenTheRealServosDifferFromTheirCalibration) {
    Scenario step = builtinScenario("step");
    step.twin.servoBacklashDeg = 1.0;  // twice what rig.json says
    step.twin.servoDeadBandUs = 8.0;
    step.twin.servoTrimErrorDeg = {1.5, -0.75, 0.75};
    const RunMetrics m = run(step);
    ASSERT_TRUE(m.settlingS.has_value());
    EXPECT_LE(*m.settlingS, 2.0);
    EXPECT_LT(m.rmsMm.value(), 1.5);
}

// The vision issue's closed loop: the twin seen through rendered frames and the real plate and
// ball detectors instead of the sensor model; the same 10 cm step settles within 2.0 s.
TEST_F(ClosedLoop, StepThroughRenderedFramesAndTheRealVisionSettlesWithinTwoSeconds) {
    Scenario step = builtinScenario("step");
    step.renderedCamera = true;
    step.durationS = 4.0;
    const RunMetrics m = run(step);
    ASSERT_FALSE(m.fell);
    ASSERT_TRUE(m.settlingS.has_value());
    EXPECT_LE(*m.settlingS, 2.0);
    EXPECT_LE(m.overshootPct.value(), 10.0);
}

// The motion issue's last target: the fast circle followed through rendered frames (with their
// sensor noise) and the real vision comes within a fifth of the model sensor's figure. Both are
// noisy, so each side is the mean of seeds 1-3 (one seed's figure scatters by about 8 %).
// Measured: model 0.82 mm, rendered 0.75 mm.
TEST_F(ClosedLoop, TheCircleThroughRenderedFramesIsWithinAFifthOfTheModelSensorsFigure) {
    Scenario circle = builtinScenario("fast-circle");
    circle.durationS = 8.0;  // the second lap is measured
    double rmsMm[2] = {0.0, 0.0};
    for (int rendered = 0; rendered < 2; ++rendered) {
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            circle.seed = seed;
            circle.renderedCamera = rendered == 1;
            const RunMetrics m = run(circle);
            ASSERT_FALSE(m.fell) << "seed " << seed;
            rmsMm[rendered] += m.rmsMm.value() / 3.0;
        }
    }
    std::printf("circle r 8 cm, 4 s: model sensor %.2f mm, rendered frames %.2f mm RMS\n", rmsMm[0],
                rmsMm[1]);
    EXPECT_LE(std::abs(rmsMm[1] - rmsMm[0]), 0.2 * rmsMm[0]);
}

// A ball that loses speed by itself (rolling damping 0.4 /s, within the population's 0.1–0.6)
// trails every path by what it loses, and the plate-offset estimate chases that round the lap.
// With the damping in the rig file (commissioning's ball step fits it) the estimator and the
// feedforward make it up: on seeds 1–3 the 8 cm circle fell from 2.7–2.9 mm RMS to 0.89–0.94
// (the undamped twin's 0.90) and the planned step from 0.72–0.75 s to 0.67–0.68 s.
TEST_F(ClosedLoop, TheRigFilesRollingDampingIsMadeUpOnPathsAndSteps) {
    config::RigConfig known = rig;
    known.rollingDampingPerS = 0.4;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        for (const char* name : {"fast-circle", "step"}) {
            Scenario s = builtinScenario(name);
            s.twin.rollingDampingPerS = 0.4;
            s.seed = seed;
            const auto gains = control::defaultControllerGains();
            const RunMetrics unaware = computeMetrics(runClosedLoop(rig, s, gains), s);
            const RunMetrics aware = computeMetrics(runClosedLoop(known, s, gains), s);
            ASSERT_FALSE(unaware.fell || aware.fell) << name << " seed " << seed;
            if (s.trajectory) {
                EXPECT_LT(*aware.rmsMm, 0.45 * *unaware.rmsMm) << "seed " << seed;
                EXPECT_LT(*aware.rmsMm, 1.1) << "seed " << seed;
            } else {
                ASSERT_TRUE(aware.settlingS && unaware.settlingS) << "seed " << seed;
                EXPECT_LE(*aware.settlingS, *unaware.settlingS - 0.03) << "seed " << seed;
            }
        }
    }
}

TEST_F(ClosedLoop, LongerCameraLatencyIsCompensatedFromTheTimestamps) {
    Scenario step = builtinScenario("step");
    step.twin.cameraLatencyS = 0.080;
    const RunMetrics m = run(step);
    ASSERT_TRUE(m.settlingS.has_value());
    EXPECT_LE(*m.settlingS, 2.5);
    EXPECT_LT(m.rmsMm.value(), 1.5);
}

}  // namespace
}  // namespace ballplate::twin

namespace ballplate::twin {
namespace {

// A held ball: the estimator's offset drifts by a twentieth while the ball is held, so camera
// noise turns into less tilt. On the default twin, seeds 1-5: 0.30 mm RMS against 0.48 mm at
// the full drift (docs/control.md has the floor beside them, 0.24 mm); 0.33 mm leaves room for
// the seeds' spread of ±0.04 mm.
TEST_F(ClosedLoop, AHeldBallIsHeldCloserWhileTheOffsetDriftsSlowly) {
    auto meanHoldMm = [&](double heldShare) {
        control::ControllerGains gains = control::defaultControllerGains();
        gains.estimator.heldBiasDriftShare = heldShare;
        double sum = 0.0;
        for (std::uint64_t seed = 1; seed <= 5; ++seed) {
            Scenario hold = builtinScenario("hold");
            hold.seed = seed;
            sum += run(hold, gains).rmsMm.value();
        }
        return sum / 5.0;
    };
    const double held = meanHoldMm(control::EstimatorTuning{}.heldBiasDriftShare);
    const double full = meanHoldMm(1.0);
    EXPECT_LT(held, 0.33);
    EXPECT_GT(full, 1.4 * held);
}

// Gear play holds its ball only through the tilt's jitter, which the slow drift calms: a rig
// with 1.6° of play, 8.8 µs of dead band, a 95 fps camera 86 ms late (one of the tuning
// population's) keeps its ball within 5 mm from 3 s to 16 s after the step on all six held-out
// seeds, as at the full drift; when a hold began after 1 s within 2 mm, four of them wandered out.
TEST_F(ClosedLoop, ARigWithPlayStaysSettledWhileItsBallIsHeld) {
    for (std::uint64_t seed = 101; seed <= 106; ++seed) {
        Scenario step = builtinScenario("step");
        step.durationS = 16.0;
        step.seed = seed;
        step.twin.servoBacklashDeg = 1.6067;
        step.twin.servoDeadBandUs = 8.787;
        step.twin.cameraFps = 94.80;
        step.twin.cameraLatencyS = 0.08618;
        step.twin.servoSpeedDegPerS = 554.5;
        const RunMetrics m = run(step);
        ASSERT_TRUE(m.settlingS.has_value()) << "seed " << seed;
        EXPECT_LT(*m.settlingS, 3.0) << "seed " << seed;
    }
}

}  // namespace
}  // namespace ballplate::twin

namespace ballplate::twin {
namespace {

// Each lap's RMS error from the path (the samples' setpoint is the path itself when laps are
// learnt), for laps wholly inside the run.
std::vector<double> lapRmsMm(const SimRun& run, double lapS) {
    std::vector<double> sum, count;
    for (const SimSample& s : run.samples) {
        const auto lap = static_cast<std::size_t>(s.timeS / lapS);
        if (lap >= sum.size()) {
            sum.resize(lap + 1, 0.0);
            count.resize(lap + 1, 0.0);
        }
        sum[lap] += std::pow(s.ball.xM - s.setpoint.xM, 2) + std::pow(s.ball.yM - s.setpoint.yM, 2);
        count[lap] += 1.0;
    }
    std::vector<double> rms;
    for (std::size_t lap = 0; lap + 1 < sum.size(); ++lap)
        rms.push_back(1000.0 * std::sqrt(sum[lap] / count[lap]));
    return rms;
}

double meanOf(const std::vector<double>& v, std::size_t from, std::size_t to) {
    double sum = 0.0;
    for (std::size_t i = from; i < to; ++i)
        sum += v[i];
    return sum / static_cast<double>(to - from);
}

// The 8 cm circle in 4 s, 20 laps, learnt lap by lap against the same run without: on the default
// twin, under 100 ms of camera latency and with 1° of play, learning takes out a fifth or more of
// the error from the fourth lap on (seeds 1-3 of the bench: 0.89 -> 0.53, 1.11 -> 0.77, 0.84 ->
// 0.65 mm), and the last five laps are no worse than laps 4-8 (it does not diverge).
TEST_F(ClosedLoop, APathThatRepeatsIsLearntLapByLapAndStaysLearnt) {
    struct Case {
        const char* name;
        double latencyS;
        double playDeg;
    };
    for (const Case& c : {Case{"default", 0.050, 0.5}, Case{"100 ms latency", 0.100, 0.5},
                          Case{"1 deg play", 0.050, 1.0}}) {
        std::vector<double> laps[2];
        for (int learn = 0; learn < 2; ++learn) {
            Scenario circle = builtinScenario("fast-circle");
            circle.durationS = 20 * 4.0 + 0.5;
            circle.twin.cameraLatencyS = c.latencyS;
            circle.twin.servoBacklashDeg = c.playDeg;
            circle.learnLaps = learn == 1;
            const RunMetrics m = run(circle);
            ASSERT_FALSE(m.fell) << c.name;
            laps[learn] = lapRmsMm(last, 4.0);
            ASSERT_EQ(laps[learn].size(), 20u) << c.name;
        }
        const double without = meanOf(laps[0], 3, 20), with = meanOf(laps[1], 3, 20);
        EXPECT_LT(with, 0.8 * without) << c.name;
        EXPECT_LE(meanOf(laps[1], 15, 20), 1.1 * meanOf(laps[1], 3, 8)) << c.name;
        std::printf("%s: laps 4-20 %.2f mm learnt, %.2f mm not\n", c.name, with, without);
    }
}

// Commissioned (the rig file says how the ball slows: here not at all), a learnt path's offset
// estimate drifts slowly (at a fiftieth of its rate for this 30 fps camera) and the learner takes
// what repeats: over laps 4-20 (seed 1) the default twin's circle and the 100 ms one are held at
// most 0.7x as far off as with the shipped file (0.55x and 0.52x; at half the drift, whatever the
// camera, they were about 0.8x; motion_bench has the figures over seeds 1-3).
TEST_F(ClosedLoop, ACommissionedRigLearnsThePathCloser) {
    config::RigConfig commissioned = rig;
    commissioned.rollingDampingPerS = 0.0;
    for (const double latencyS : {0.050, 0.100}) {
        double mm[2];
        for (int measured = 0; measured < 2; ++measured) {
            Scenario circle = builtinScenario("fast-circle");
            circle.durationS = 20 * 4.0 + 0.5;
            circle.twin.cameraLatencyS = latencyS;
            circle.learnLaps = true;
            const SimRun r = runClosedLoop(measured ? commissioned : rig, circle,
                                           control::defaultControllerGains());
            ASSERT_FALSE(r.fellAtS);
            mm[measured] = meanOf(lapRmsMm(r, 4.0), 3, 20);
        }
        std::printf("%.0f ms latency: laps 4-20 %.2f mm commissioned, %.2f mm shipped file\n",
                    1000 * latencyS, mm[1], mm[0]);
        EXPECT_LT(mm[1], 0.7 * mm[0]) << latencyS << " s latency";
    }
}

// The target for learnt paths on the default twin with its commissioned file: the 8 cm circle in
// 4 s and the 7 cm figure-eight in 8 s within 0.3 mm RMS from the path over laps 4-20, the mean
// of seeds 1-3 (0.29 and 0.28 mm; 0.33 and 0.30 before a learnt path smoothed the ball's rate:
// what is left is camera noise, and the hold's floor on this twin is 0.27 mm).
TEST_F(ClosedLoop, ACommissionedDefaultTwinLearnsCircleAndFigureEightWithinThreeTenthsOfAMm) {
    config::RigConfig commissioned = rig;
    commissioned.rollingDampingPerS = 0.0;
    for (const char* name : {"fast-circle", "figure8"}) {
        double meanMm = 0.0;
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            Scenario path = builtinScenario(name);
            const double lapS = path.trajectory->spec.periodS;
            path.durationS = 20 * lapS;
            path.learnLaps = true;
            path.seed = seed;
            const SimRun r = runClosedLoop(commissioned, path, control::defaultControllerGains());
            ASSERT_FALSE(r.fellAtS) << name << " seed " << seed;
            meanMm += 1000.0 * rmsFromPathM(r, path.trajectory->spec, 3 * lapS) / 3.0;
        }
        std::printf("%s learnt, commissioned: laps 4-20 %.3f mm, seeds 1-3\n", name, meanMm);
        EXPECT_LE(meanMm, 0.30) << name;
    }
}

// Learning over drawn rigs, each with the rig file its commissioning writes (play and damping):
// the 8 cm circle over laps 4-20 is closer learnt than not (0.50-0.67 against 0.75-0.92 mm;
// 1.33 against 1.55 and 0.87 against 1.08 on the two with 1.8-2° of play), and the last five
// laps are no worse than laps 4-8 beyond a lap's scatter, on each of six rigs (seed 5).
TEST_F(ClosedLoop, DrawnRigsLearnAPathLapByLapWithoutDiverging) {
    for (const TwinParams& twin : drawTwins(6, 5)) {
        const config::RigConfig file = commission::commissionedRigFile(rig, twin);
        std::vector<double> laps[2];
        for (int learn = 0; learn < 2; ++learn) {
            Scenario circle = builtinScenario("fast-circle");
            circle.durationS = 20 * 4.0 + 0.5;
            circle.twin = twin;
            circle.learnLaps = learn == 1;
            const SimRun r = runClosedLoop(file, circle, control::defaultControllerGains());
            ASSERT_FALSE(r.fellAtS) << describeDrawnTwin(twin);
            laps[learn] = lapRmsMm(r, 4.0);
            ASSERT_EQ(laps[learn].size(), 20u) << describeDrawnTwin(twin);
        }
        const double without = meanOf(laps[0], 3, 20), with = meanOf(laps[1], 3, 20);
        std::printf("%s: laps 4-20 %.2f mm learnt, %.2f mm not; 16-20 %.2f, 4-8 %.2f\n",
                    describeDrawnTwin(twin).c_str(), with, without, meanOf(laps[1], 15, 20),
                    meanOf(laps[1], 3, 8));
        EXPECT_LT(with, 0.95 * without) << describeDrawnTwin(twin);
        // A lap's RMS scatters by about ±0.05 mm at half a millimetre (camera noise); a learner
        // that diverges grows without bound.
        EXPECT_LE(meanOf(laps[1], 15, 20), 1.1 * meanOf(laps[1], 3, 8) + 0.05)
            << describeDrawnTwin(twin);
    }
}

// Slow servos under a slow camera (drawn: 172 ms, 155 deg/s, and 179 ms, 167 deg/s): pushed at
// the centre, the defaults ask for 15-18 deg a frame, the plate lags them by 5-10 deg, each
// command meets a plate the estimator thinks is elsewhere and the loop rings until the ball
// leaves. Commands paced to the servos' speed are ones the plate follows, and no run drops the
// ball.
TEST_F(ClosedLoop, CommandsPacedToSlowServosKeepAPushedBallOnThePlate) {
    for (const TwinParams& twin : {drawTwins(18, 2031)[17], drawTwins(10, 2033)[9]}) {
        control::ControllerGains paced = control::defaultControllerGains();
        paced.tiltRateLimitRadPerS = degToRad(twin.servoSpeedDegPerS);
        int fellUnpaced = 0, fellPaced = 0;
        for (std::uint64_t seed = 101; seed <= 106; ++seed) {
            Scenario push = builtinScenario("push");
            push.twin = twin;
            push.seed = seed;
            fellUnpaced += run(push).fell;
            fellPaced += run(push, paced).fell;
            double largestTurnRad = 0.0;
            for (std::size_t k = 1; k < last.samples.size(); ++k) {
                const auto& a = last.samples[k - 1].commandTilt;
                const auto& b = last.samples[k].commandTilt;
                largestTurnRad = std::max(
                    largestTurnRad, std::hypot(b.alphaRad - a.alphaRad, b.betaRad - a.betaRad));
            }
            // A sample's 10 ms and a frame's 11-12 ms at the servos' speed: 3.4-3.7 deg, where
            // the unpaced commands turn 15-18 deg a frame.
            EXPECT_LE(largestTurnRad, degToRad(twin.servoSpeedDegPerS) * 0.022) << seed;
        }
        std::printf("%s: fell on %d of 6 seeds unpaced, %d paced\n",
                    describeDrawnTwin(twin).c_str(), fellUnpaced, fellPaced);
        EXPECT_GE(fellUnpaced, 4) << describeDrawnTwin(twin);
        EXPECT_EQ(fellPaced, 0) << describeDrawnTwin(twin);
    }
}

}  // namespace
}  // namespace ballplate::twin
