#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "ballplate/common/units.hpp"
#include "ballplate/control/lap_learner.hpp"

namespace ballplate::control {
namespace {

constexpr double kLapS = 4.0;
constexpr double kRadiusM = 0.08;

double pathX(double tS) {
    return kRadiusM * std::cos(2.0 * kPi * tS / kLapS);
}

// A loop that runs its path `shortShare` short and `offsetM` off, seen with `noiseM` of noise,
// and whose aim's correction shows 0.1 s late (the learner's lead). Returns each lap's RMS
// error, x only.
std::vector<double> lapErrors(LapLearner& learner, int laps, double shortShare, double offsetM,
                              double noiseM, unsigned seed) {
    std::mt19937 random(seed);
    std::normal_distribution<double> noise(0.0, noiseM);
    std::vector<double> rms;
    const double frameS = 1.0 / 30.0;
    for (int lap = 0; lap < laps; ++lap) {
        double sum = 0.0;
        int count = 0;
        for (double t = lap * kLapS; t < (lap + 1) * kLapS - 1e-9; t += frameS) {
            const double aimedAt = t - 0.1;
            const double ball = (1.0 - shortShare) * pathX(t) + offsetM +
                                (aimedAt >= 0.0 ? learner.correctionAt(aimedAt).xM : 0.0);
            const double error = pathX(t) - ball;
            learner.observe(t, error + noise(random), 0.0);
            sum += error * error;
            ++count;
        }
        rms.push_back(std::sqrt(sum / count));
    }
    return rms;
}

TEST(LapLearner, AnErrorThatRepeatsEachLapIsLearntAway) {
    LapLearner learner(kLapS);
    const std::vector<double> rms = lapErrors(learner, 12, 0.03, 0.001, 0.0, 1);
    EXPECT_EQ(learner.lapsLearnt(), 10);         // the first lap is watched, the last not yet over
    EXPECT_NEAR(rms[1], rms[0], 1e-3 * rms[0]);  // nothing learnt during the first two laps
    EXPECT_LT(rms[11], 0.1 * rms[0]);
    for (int lap = 3; lap < 12; ++lap)
        EXPECT_LT(rms[lap], rms[lap - 1] * 1.01) << lap;
}

// Camera noise alone (0.3 mm) is not learnt: over 20 laps of a loop with no error of its own,
// the correction stays a fraction of it (each lap takes 0.3 of an average over about 8 frames,
// and the loop gives back what the correction moved: 0.045 mm per axis in the long run).
TEST(LapLearner, NoiseThatDoesNotRepeatIsNotLearnt) {
    LapLearner learner(kLapS);
    const std::vector<double> rms = lapErrors(learner, 20, 0.0, 0.0, 0.0003, 7);
    EXPECT_EQ(learner.lapsLearnt(), 18);
    double sum = 0.0;
    for (int k = 0; k < 400; ++k)
        sum += std::pow(learner.correctionAt(k * kLapS / 400).xM, 2);
    EXPECT_LT(std::sqrt(sum / 400), 0.3 * 0.0003);
    EXPECT_LT(rms.back(), 0.3 * 0.0003);
}

TEST(LapLearner, TheCorrectionIsBoundedAndAMostlyUnseenLapTeachesNothing) {
    LapLearner::Settings settings;
    settings.mostM = 0.005;
    LapLearner learner(kLapS, settings);
    for (double t = 0.0; t < 6 * kLapS; t += 0.01)
        learner.observe(t, 0.5, -0.5);  // half a metre off, every lap
    EXPECT_LE(std::hypot(learner.correctionAt(1.0).xM, learner.correctionAt(1.0).yM),
              0.005 + 1e-12);
    LapLearner blind(kLapS);
    for (double t = 0.0; t < 4 * kLapS; t += 0.01) {
        if (t < kLapS || std::fmod(t, kLapS) < 0.5)  // laps 1-3: only an eighth seen
            blind.observe(t, 0.002, 0.0);
    }
    EXPECT_EQ(blind.lapsLearnt(), 0);
    EXPECT_DOUBLE_EQ(blind.correctionAt(0.2).xM, 0.0);
    learner.reset();
    EXPECT_EQ(learner.lapsLearnt(), 0);
    EXPECT_DOUBLE_EQ(learner.correctionAt(1.0).xM, 0.0);
    learner.observe(std::nan(""), 0.1, 0.1);
    learner.observe(1e300, 0.1, 0.1);
    learner.observe(-1.0, 0.1, 0.1);
    learner.observe(1.0, std::nan(""), 0.1);
    EXPECT_DOUBLE_EQ(learner.correctionAt(1.0).yM, 0.0);
}

TEST(LapLearner, RefusesALapOrSettingsThatMeanNothing) {
    EXPECT_THROW(LapLearner(0.0), std::invalid_argument);
    EXPECT_THROW(LapLearner(std::nan("")), std::invalid_argument);
    LapLearner::Settings s;
    s.gain = 1.5;
    EXPECT_THROW(LapLearner(kLapS, s), std::invalid_argument);
    s = {};
    s.leadS = kLapS;
    EXPECT_THROW(LapLearner(kLapS, s), std::invalid_argument);
    s = {};
    s.bins = 2;
    EXPECT_THROW(LapLearner(kLapS, s), std::invalid_argument);
}

}  // namespace
}  // namespace ballplate::control
