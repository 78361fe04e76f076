#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ballplate/twin/twin_population.hpp"

namespace ballplate::twin {
namespace {

// Where a drawn figure fell in its range, 0 at the low end and 1 at the high end.
struct Spread {
    double low = 1.0, high = 0.0;
    void add(double value, double from, double to) {
        const double at = (value - from) / (to - from);
        EXPECT_GE(at, 0.0);
        EXPECT_LE(at, 1.0);
        low = std::min(low, at);
        high = std::max(high, at);
    }
    // 200 uniform draws leave less than 5 % of a range untouched at either end (the chance that
    // none lands there is 0.95^200, about 3e-5).
    void coversTheRange(const char* name) const {
        EXPECT_LT(low, 0.05) << name;
        EXPECT_GT(high, 0.95) << name;
    }
};

TEST(TwinPopulation, DrawsEveryFigureAcrossItsWholeRangeAndOnlyThere) {
    const TwinRanges r;
    Spread latency, fps, speed, play, band, trim, damping, scale;
    for (const TwinParams& t : drawTwins(200, 1)) {
        EXPECT_TRUE(t.validate().empty()) << t.validate();
        latency.add(t.cameraLatencyS, r.cameraLatencyMinS, r.cameraLatencyMaxS);
        fps.add(t.cameraFps, r.cameraFpsMin, r.cameraFpsMax);
        speed.add(t.servoSpeedDegPerS, r.servoSpeedMinDegPerS, r.servoSpeedMaxDegPerS);
        play.add(t.servoBacklashDeg, 0.0, r.backlashMaxDeg);
        band.add(t.servoDeadBandUs, r.deadBandMinUs, r.deadBandMaxUs);
        for (double trimDeg : t.servoTrimErrorDeg)
            trim.add(trimDeg, -r.hornTrimMaxDeg, r.hornTrimMaxDeg);
        damping.add(t.rollingDampingPerS, r.rollingDampingMinPerS, r.rollingDampingMaxPerS);
        // One servo's pulse map is off; the other two are as configured.
        const int off = static_cast<int>(std::count_if(
            t.servoPulseScale.begin(), t.servoPulseScale.end(), [](double s) { return s != 1.0; }));
        EXPECT_LE(off, 1);
        for (double s : t.servoPulseScale) {
            if (s != 1.0)
                scale.add(s, 1.0 - r.pulseScaleMaxShare, 1.0 + r.pulseScaleMaxShare);
        }
        // What the ranges leave alone keeps the twin's defaults.
        EXPECT_EQ(t.linkLatencyS, TwinParams{}.linkLatencyS);
        EXPECT_EQ(t.ballRollingFraction, TwinParams{}.ballRollingFraction);
    }
    latency.coversTheRange("latency");
    fps.coversTheRange("fps");
    speed.coversTheRange("servo speed");
    play.coversTheRange("backlash");
    band.coversTheRange("dead band");
    trim.coversTheRange("trims");
    damping.coversTheRange("damping");
    scale.coversTheRange("pulse scale");
}

TEST(TwinPopulation, TheSameSeedDrawsTheSameRigsAndAnotherSeedOthers) {
    const auto a = drawTwins(5, 42), b = drawTwins(5, 42), c = drawTwins(5, 43);
    for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(a[i].cameraLatencyS, b[i].cameraLatencyS);
        EXPECT_EQ(a[i].servoTrimErrorDeg, b[i].servoTrimErrorDeg);
        EXPECT_EQ(a[i].servoPulseScale, b[i].servoPulseScale);
        EXPECT_NE(a[i].cameraLatencyS, c[i].cameraLatencyS);
    }
    // The description names the drawn figures.
    EXPECT_NE(describeDrawnTwin(a[0]).find(" ms, "), std::string::npos);
}

}  // namespace
}  // namespace ballplate::twin
