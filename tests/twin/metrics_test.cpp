#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ballplate/common/units.hpp"
#include "ballplate/twin/metrics.hpp"

namespace ballplate::twin {
namespace {

// 17 laps of an 8 cm circle in 4 s sampled every 10 ms: the ball off the path by an error that
// comes back each lap (`repeatingAmplitudeM` in x along sin 2θ) plus white noise of
// `noisePerAxisM`.
SimRun circleRun(const control::TrajectorySpec& circle, double repeatingAmplitudeM,
                 double noisePerAxisM, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, noisePerAxisM);
    SimRun run;
    for (int k = 0; k <= 17 * 400; ++k) {
        SimSample s;
        s.timeS = 0.01 * k;
        const control::Setpoint p = control::trajectorySetpoint(circle, s.timeS);
        const double theta = 2.0 * kPi * s.timeS / circle.periodS;
        s.ball.xM = p.xM + repeatingAmplitudeM * std::sin(2.0 * theta) + noise(rng);
        s.ball.yM = p.yM + noise(rng);
        run.samples.push_back(s);
    }
    return run;
}

// The built-in fast circle: 8 cm in 4 s.
control::TrajectorySpec eightCmCircle() {
    return builtinScenario("fast-circle").trajectory->spec;
}

// What repeats is a 0.3 mm sine (0.212 mm RMS), what varies 0.3 mm per axis (0.424 mm RMS in
// the plane). Each of the 200 points of a lap holds 2 samples a lap, so its mean over 17 laps
// keeps 0.073 mm of the noise, which the split takes out: with no repeating error at all it
// reports under 0.03 mm, not the 0.07 a plain mean would.
TEST(LapErrorSplit, TellsWhatRepeatsEachLapFromWhatVaries) {
    const control::TrajectorySpec circle = eightCmCircle();
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const LapErrorSplit both =
            splitLapError(circleRun(circle, 0.0003, 0.0003, seed), circle, 0.0);
        EXPECT_EQ(both.laps, 17);
        EXPECT_NEAR(both.repeatingM, 0.0003 / std::sqrt(2.0), 0.00002) << seed;
        EXPECT_NEAR(both.varyingM, 0.0003 * std::sqrt(2.0), 0.00002) << seed;
        const LapErrorSplit noiseOnly =
            splitLapError(circleRun(circle, 0.0, 0.0003, seed), circle, 0.0);
        EXPECT_LT(noiseOnly.repeatingM, 0.00003) << seed;
        const LapErrorSplit repeatsOnly =
            splitLapError(circleRun(circle, 0.0003, 0.0, seed), circle, 0.0);
        EXPECT_NEAR(repeatsOnly.repeatingM, 0.0003 / std::sqrt(2.0), 0.000005) << seed;
        EXPECT_LT(repeatsOnly.varyingM, 0.00001) << seed;
    }
    // Fewer than two laps cannot tell the two apart.
    EXPECT_EQ(splitLapError(circleRun(circle, 0.0003, 0.0003, 1), circle, 62.0).laps, 1);
    EXPECT_EQ(splitLapError(circleRun(circle, 0.0003, 0.0003, 1), circle, 62.0).repeatingM, 0.0);
}

}  // namespace
}  // namespace ballplate::twin
