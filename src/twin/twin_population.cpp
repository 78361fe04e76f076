#include "ballplate/twin/twin_population.hpp"

#include <cmath>
#include <cstdio>

namespace ballplate::twin {
namespace {

// splitmix64: a small generator whose sequence is fixed by its definition, so a seed draws the
// same rigs whatever the standard library (std::uniform_real_distribution is not portable).
class Draw {
  public:
    explicit Draw(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform(double low, double high) {
        return low + (high - low) * static_cast<double>(next() >> 11) * 0x1.0p-53;
    }
    int index(int count) { return static_cast<int>(next() % static_cast<std::uint64_t>(count)); }

  private:
    std::uint64_t state_;
};

}  // namespace

std::vector<TwinParams> drawTwins(int count, std::uint64_t seed, const TwinRanges& r) {
    Draw draw(seed);
    std::vector<TwinParams> twins;
    for (int i = 0; i < count; ++i) {
        TwinParams t;
        t.cameraLatencyS = draw.uniform(r.cameraLatencyMinS, r.cameraLatencyMaxS);
        t.cameraFps = draw.uniform(r.cameraFpsMin, r.cameraFpsMax);
        t.servoSpeedDegPerS = draw.uniform(r.servoSpeedMinDegPerS, r.servoSpeedMaxDegPerS);
        t.servoBacklashDeg = draw.uniform(0.0, r.backlashMaxDeg);
        t.servoDeadBandUs = draw.uniform(r.deadBandMinUs, r.deadBandMaxUs);
        for (double& trim : t.servoTrimErrorDeg)
            trim = draw.uniform(-r.hornTrimMaxDeg, r.hornTrimMaxDeg);
        t.rollingDampingPerS = draw.uniform(r.rollingDampingMinPerS, r.rollingDampingMaxPerS);
        const int off = draw.index(3);
        t.servoPulseScale[off] = 1.0 + draw.uniform(-r.pulseScaleMaxShare, r.pulseScaleMaxShare);
        twins.push_back(t);
    }
    return twins;
}

std::string describeDrawnTwin(const TwinParams& t) {
    int off = 0;
    for (int i = 0; i < 3; ++i) {
        if (std::abs(t.servoPulseScale[i] - 1.0) > std::abs(t.servoPulseScale[off] - 1.0))
            off = i;
    }
    char text[200];
    std::snprintf(
        text, sizeof text,
        "%.0f ms, %.0f fps, %.0f deg/s, play %.1f deg, band %.1f us, trims %+.1f/%+.1f/%+.1f "
        "deg, damping %.2f /s, servo %d scale %+.1f %%",
        1000.0 * t.cameraLatencyS, t.cameraFps, t.servoSpeedDegPerS, t.servoBacklashDeg,
        t.servoDeadBandUs, t.servoTrimErrorDeg[0], t.servoTrimErrorDeg[1], t.servoTrimErrorDeg[2],
        t.rollingDampingPerS, off + 1, 100.0 * (t.servoPulseScale[off] - 1.0));
    return text;
}

}  // namespace ballplate::twin
