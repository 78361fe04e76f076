#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "ballplate/common/units.hpp"
#include "ballplate/control/ball_estimator.hpp"

namespace ballplate::control {
namespace {

constexpr double kRolling = 0.6 * kGravityMps2;

EstimatorParams quietParams() {
    EstimatorParams p;
    p.measurementNoiseM = 0.0003;
    return p;
}

// A ball rolling under a known constant tilt, seen at 30 fps with 0.3 mm noise: after a second
// the filter knows its velocity to under 1 cm/s; differencing frames gives ~13 mm/s of noise.
TEST(BallEstimator, TracksVelocityUnderAKnownTilt) {
    BallEstimator estimator(quietParams(), {0.0, 0.1, 0.05});
    const double beta = degToRad(2.0);
    const double a = kRolling * std::sin(beta);
    estimator.commandSent(-1.0, {0.0, beta});
    std::mt19937 random(3);
    std::normal_distribution<double> noise(0.0, 0.0003);
    double worstLate = 0.0;
    for (int k = 0; k <= 60; ++k) {
        const double t = k / 30.0;
        estimator.measure({true, 0.5 * a * t * t + noise(random), noise(random), t, {}});
        if (t >= 1.0) {
            worstLate = std::max(worstLate, std::abs(estimator.predictAt(t).vxMps - a * t));
        }
    }
    EXPECT_LT(worstLate, 0.010);
}

BallMeasurement seenOnTiltedPlate(double timeS, const kinematics::Tilt& plateTilt) {
    BallMeasurement m{true, 0.05, 0.0, timeS, {}};
    m.plateTilt = plateTilt;
    return m;
}

double biasXAfterFirstSight(BallEstimator& estimator, const BallMeasurement& m) {
    estimator.measure(m);
    return estimator.predictAt(m.timeS).biasXMps2;
}

// A plate seen 1.5° off level at the first sight (horns off, the plate still) starts the
// offset at 3/5·g·sin 1.5°; against a plate held at 5°, at what the extra 1.5° adds. A seen tilt
// within one frame's pose error (0.3°), one no level plate can have (6°), one seen while the
// plate may still be turning (its command took effect 50 ms before), or no seen tilt at all,
// start it at nothing, as before.
TEST(BallEstimator, APlateSeenTiltedAtTheStartStartsTheOffsetThere) {
    const double b15 = degToRad(1.5);
    BallEstimator estimator(quietParams());
    EXPECT_NEAR(biasXAfterFirstSight(estimator, seenOnTiltedPlate(0.0, {0.0, b15})),
                kRolling * std::sin(b15), 1e-9);
    EXPECT_NEAR(estimator.predictAt(0.0).biasYMps2, 0.0, 1e-12);
    const double b5 = degToRad(5.0), b65 = degToRad(6.5);
    estimator.reset({0.0, b5});
    EXPECT_NEAR(biasXAfterFirstSight(estimator, seenOnTiltedPlate(0.0, {0.0, b65})),
                kRolling * (std::sin(b65) - std::sin(b5)), 1e-9);
    for (double unsure : {0.3, 6.0}) {
        estimator.reset();
        EXPECT_EQ(biasXAfterFirstSight(estimator, seenOnTiltedPlate(0.0, {0.0, degToRad(unsure)})),
                  0.0)
            << unsure << " deg";
    }
    estimator.reset();
    estimator.commandSent(0.95 - estimator.tuning().actuationDelayS, {});
    EXPECT_EQ(biasXAfterFirstSight(estimator, seenOnTiltedPlate(1.0, {0.0, b15})), 0.0);
    estimator.reset();
    EXPECT_EQ(biasXAfterFirstSight(estimator, {true, 0.05, 0.0, 0.0, {}}), 0.0);
    // Only a first sight: a plate seen tilted later is the offset's to learn from the ball.
    estimator.measure(seenOnTiltedPlate(0.5, {0.0, degToRad(3.0)}));
    EXPECT_LT(std::abs(estimator.predictAt(0.5).biasXMps2), 0.01);
}

// The controller switched on with the plate held at 5° (a jog before Balance): the ball rolls
// under that tilt until the first command takes effect, not under a level plate.
TEST(BallEstimator, TheTiltInForceAtAResetActsUntilTheFirstCommand) {
    BallEstimator estimator(quietParams(), {0.03, 0.1, 0.05});
    const double b5 = degToRad(5.0);
    estimator.reset({0.0, b5});
    estimator.measure({true, 0.05, 0.0, 0.0, {}});
    EXPECT_NEAR(estimator.predictAt(0.2).vxMps, 0.2 * kRolling * std::sin(b5), 1e-9);
    estimator.commandSent(0.1, {});  // level from 0.13 s
    EXPECT_NEAR(estimator.predictAt(0.2).vxMps, 0.13 * kRolling * std::sin(b5), 1e-9);
}

TEST(BallEstimator, PredictionFollowsTheCommandsAlreadySent) {
    BallEstimator estimator(quietParams(), {0.03, 0.1, 0.05});
    for (int k = 0; k <= 30; ++k)
        estimator.measure({true, 0.0, 0.0, k / 30.0, {}});
    // A tilt sent at t = 1 s acts from 1.03 s: at 1.2 s the ball has rolled for 0.17 s.
    const double alpha = degToRad(3.0);
    estimator.commandSent(1.0, {alpha, 0.0});
    const EstimatedBall at = estimator.predictAt(1.2);
    const double a = -kRolling * std::sin(alpha);
    EXPECT_NEAR(at.yM, 0.5 * a * 0.17 * 0.17, 2e-4);
    EXPECT_NEAR(at.vyMps, a * 0.17, 2e-3);
    EXPECT_NEAR(at.xM, 0.0, 2e-4);
}

TEST(BallEstimator, LatencyCompensationBeatsTheLastMeasurement) {
    BallEstimator estimator(quietParams());
    const double v = 0.2;  // rolling freely at 20 cm/s on a level plate
    estimator.commandSent(-1.0, {});
    for (int k = 0; k <= 30; ++k)
        estimator.measure({true, v * k / 30.0, 0.0, k / 30.0, {}});
    const double now = 1.0 + 0.05;  // the camera's 50 ms latency
    EXPECT_NEAR(estimator.predictAt(now).xM, v * now, 0.001);
    EXPECT_GT(std::abs(v * now - v * 1.0), 0.009);  // the raw measurement is 1 cm behind
}

TEST(BallEstimator, LearnsAPlateOffsetAsBias) {
    BallEstimator estimator(quietParams());
    const double hidden = kRolling * std::sin(degToRad(0.3));  // plate 0.3° off, unknown
    estimator.commandSent(-1.0, {});
    for (int k = 0; k <= 90; ++k) {
        const double t = k / 30.0;
        estimator.measure({true, 0.5 * hidden * t * t, 0.0, t, {}});
    }
    EXPECT_NEAR(estimator.predictAt(3.0).biasXMps2, hidden, 0.2 * hidden);
}

// A ball rolling out over a level plate slows by itself (0.4 /s here, within the population's
// 0.1–0.6). Knowing that, the filter learns no plate offset from it; not knowing it, it takes the
// slowing for an offset of about −c·v (−0.07 m/s² at 2 s, 0.7° of tilt a controller would then
// lean against, and one that turns with the ball's direction round every path).
TEST(BallEstimator, ABallsOwnLossOfSpeedIsNotTakenForAPlateOffset) {
    constexpr double kDampingPerS = 0.4, kSpeedMps = 0.3;
    EstimatorParams knowing = quietParams();
    knowing.rollingDampingPerS = kDampingPerS;
    BallEstimator aware(knowing), unaware(quietParams());
    auto xAt = [](double t) { return kSpeedMps * -std::expm1(-kDampingPerS * t) / kDampingPerS; };
    std::mt19937 random(9);
    std::normal_distribution<double> noise(0.0, 0.0003);
    for (BallEstimator* e : {&aware, &unaware})
        e->commandSent(-1.0, {});
    for (int k = 0; k <= 60; ++k) {  // 2 s at 30 fps
        const double t = k / 30.0;
        const BallMeasurement m{true, xAt(t) + noise(random), noise(random), t, {}};
        aware.measure(m);
        unaware.measure(m);
    }
    // The offset each has learnt after 2 s (the noise moves the aware one's by ±0.02 m/s²).
    EXPECT_LT(std::abs(aware.predictAt(2.0).biasXMps2), 0.025);
    EXPECT_LT(unaware.predictAt(2.0).biasXMps2, -0.045);
    EXPECT_NEAR(aware.predictAt(2.0).vxMps, kSpeedMps * std::exp(-kDampingPerS * 2.0), 0.01);
}

TEST(BallEstimator, RefusesADampingOutsideWhatARigFileHolds) {
    EstimatorParams p = quietParams();
    p.rollingDampingPerS = -0.1;
    EXPECT_THROW(BallEstimator{p}, std::invalid_argument);
    p.rollingDampingPerS = std::nan("");
    EXPECT_THROW(BallEstimator{p}, std::invalid_argument);
}

// A still ball under 0.3 mm of noise at 30 fps: the offset the filter learns wanders with the
// noise, less at a held share of the drift. An offset that then appears (the plate's play
// turned over) is learnt nearly as fast as by a filter never held once the share is back at 1,
// and hardly while it stays low.
TEST(BallEstimator, AHeldShareSteadiesTheOffsetAndLeavingItLearnsAChangeAsFast) {
    const EstimatorTuning tuning{0.0, 0.1, 0.14};
    BallEstimator never(quietParams(), tuning), left(quietParams(), tuning),
        stays(quietParams(), tuning);
    const double hidden = kRolling * std::sin(degToRad(0.5));
    std::mt19937 random(5);
    std::normal_distribution<double> noise(0.0, 0.0003);
    double wanderNever = 0.0, wanderHeld = 0.0;
    int wanderCount = 0;
    BallEstimator* filters[] = {&never, &left, &stays};
    double learnt[3] = {};
    for (BallEstimator* e : filters)
        e->commandSent(-1.0, {});
    for (int k = 0; k <= 210; ++k) {
        const double t = k / 30.0;
        if (k == 30) {
            left.setBiasDriftShare(0.05);
            stays.setBiasDriftShare(0.05);
        }
        if (k == 186)  // 0.2 s after the offset appears, as a ball 1.5 mm out would end a hold
            left.setBiasDriftShare(1.0);
        const double since = std::max(0.0, t - 6.0);
        const BallMeasurement m{
            true, 0.5 * hidden * since * since + noise(random), noise(random), t, {}};
        for (BallEstimator* e : filters)
            e->measure(m);
        if (k >= 187 && k < 197) {  // the first third of a second after the hold ended
            for (int i = 0; i < 3; ++i)
                learnt[i] += filters[i]->predictAt(t).biasXMps2 / 10.0;
        }
        if (t >= 3.0 && t < 6.0) {
            wanderNever += std::pow(never.predictAt(t).biasXMps2, 2);
            wanderHeld += std::pow(left.predictAt(t).biasXMps2, 2);
            ++wanderCount;
        }
    }
    EXPECT_LT(std::sqrt(wanderHeld / wanderCount), 0.5 * std::sqrt(wanderNever / wanderCount));
    // Over the third of a second after the hold ended: the never-held filter has most of the
    // offset, the one out of the hold most of that (36 % if its offset stayed as certain as the
    // hold had made it), the one still held little of it.
    EXPECT_NEAR(learnt[0], hidden, 0.3 * hidden);
    EXPECT_GT(learnt[1], 0.6 * learnt[0]);
    EXPECT_LT(learnt[2], 0.3 * learnt[0]);
}

TEST(BallEstimator, AHeldShareOutside0To1IsRefusedAndAResetEndsIt) {
    BallEstimator estimator(quietParams());
    EXPECT_THROW(estimator.setBiasDriftShare(1.5), std::invalid_argument);
    EXPECT_THROW(estimator.setBiasDriftShare(std::nan("")), std::invalid_argument);
    estimator.setBiasDriftShare(0.05);
    EXPECT_DOUBLE_EQ(estimator.biasDriftShare(), 0.05);
    estimator.reset();
    EXPECT_DOUBLE_EQ(estimator.biasDriftShare(), 1.0);
}

// A still ball under 0.3 mm of noise at 30 fps: trusting the model twice as much (half the
// unmodelled acceleration) leaves the estimated rate, which the PID's derivative acts on, much
// quieter; a white-acceleration filter's rate noise goes as that noise to the 3/4 (0.59 at half).
TEST(BallEstimator, HalfTheAccelerationNoiseQuietsTheRateOfAStillBall) {
    const EstimatorTuning tuning{0.0, 0.1, 0.0};
    BallEstimator asTuned(quietParams(), tuning), trusting(quietParams(), tuning);
    trusting.setAccelerationNoiseShare(0.5);
    std::mt19937 random(11);
    std::normal_distribution<double> noise(0.0, 0.0003);
    double rate[2] = {}, position[2] = {};
    int count = 0;
    for (BallEstimator* e : {&asTuned, &trusting})
        e->commandSent(-1.0, {});
    for (int k = 0; k <= 900; ++k) {
        const double t = k / 30.0;
        const BallMeasurement m{true, noise(random), noise(random), t, {}};
        asTuned.measure(m);
        trusting.measure(m);
        if (t < 3.0)  // past the start
            continue;
        int i = 0;
        for (const BallEstimator* e : {&asTuned, &trusting}) {
            const EstimatedBall b = e->predictAt(t);
            rate[i] += b.vxMps * b.vxMps + b.vyMps * b.vyMps;
            position[i] += b.xM * b.xM + b.yM * b.yM;
            ++i;
        }
        ++count;
    }
    const double rateRatio = std::sqrt(rate[1] / rate[0]);
    std::printf("rate noise at half the acceleration noise: %.2f of it as tuned; position %.2f\n",
                rateRatio, std::sqrt(position[1] / position[0]));
    EXPECT_LT(rateRatio, 0.8);
    EXPECT_GT(rateRatio, 0.4);
    EXPECT_LT(position[1], position[0]);
    EXPECT_GT(count, 800);
}

TEST(BallEstimator, AnAccelerationNoiseShareOutside0To1IsRefusedAndAResetEndsIt) {
    BallEstimator estimator(quietParams());
    EXPECT_THROW(estimator.setAccelerationNoiseShare(0.0), std::invalid_argument);
    EXPECT_THROW(estimator.setAccelerationNoiseShare(1.5), std::invalid_argument);
    EXPECT_THROW(estimator.setAccelerationNoiseShare(std::nan("")), std::invalid_argument);
    estimator.setAccelerationNoiseShare(0.5);
    EXPECT_DOUBLE_EQ(estimator.accelerationNoiseShare(), 0.5);
    estimator.reset();
    EXPECT_DOUBLE_EQ(estimator.accelerationNoiseShare(), 1.0);
}

TEST(BallEstimator, UnseenAndNaNMeasurementsAreIgnored) {
    BallEstimator estimator(quietParams());
    EXPECT_FALSE(estimator.predictAt(0.0).valid);
    estimator.measure({false, 0.1, 0.1, 0.0, {}});
    EXPECT_FALSE(estimator.predictAt(0.0).valid);
    estimator.measure({true, 0.02, 0.01, 0.0, {}});
    estimator.measure({true, std::nan(""), 0.01, 0.033, {}});
    const EstimatedBall at = estimator.predictAt(0.0);
    EXPECT_TRUE(at.valid);
    EXPECT_DOUBLE_EQ(at.xM, 0.02);
}

// Commands keep coming while the ball is unseen; what is kept for propagation stays bounded.
TEST(BallEstimator, CommandsKeptWhileTheBallIsUnseenAreBounded) {
    BallEstimator estimator{EstimatorParams{}};
    estimator.measure({true, 0.0, 0.0, 0.0, {}});
    for (int k = 1; k <= 30 * 60; ++k)  // a minute at 30 Hz, ball never seen again
        estimator.commandSent(k / 30.0, {0.01, 0.0});
    EXPECT_LE(estimator.commandsKept(), 20u);  // about half a second of them
}

TEST(BallEstimator, InvalidParamsAreRefused) {
    EstimatorParams p;
    p.measurementNoiseM = 0.0;
    EXPECT_THROW(BallEstimator{p}, std::invalid_argument);
    EXPECT_THROW((BallEstimator{EstimatorParams{}, {-1.0, 0.1, 0.05}}), std::invalid_argument);
    BallEstimator estimator(EstimatorParams{});
    EXPECT_THROW(estimator.retune({0.6, 0.1, 0.05}), std::invalid_argument);
    EXPECT_THROW(estimator.retune({0.03, 0.0, 0.05}), std::invalid_argument);
    EXPECT_THROW(estimator.retune({0.03, 0.1, std::nan("")}), std::invalid_argument);
    EXPECT_THROW(estimator.retune({0.03, 0.1, 0.05, 1.2}), std::invalid_argument);
    EXPECT_DOUBLE_EQ(estimator.tuning().actuationDelayS, 0.030);
}

}  // namespace
}  // namespace ballplate::control
