// The tuning's figures side by side with the default gains', on the default twin and on three
// twins that differ from it, in one run: `build/bench/tuning_bench`.
#include <chrono>
#include <cstdio>
#include <string>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/tuning/gain_tuner.hpp"
#include "bench_figures.hpp"

using namespace ballplate;

namespace {

void row(const char* twinName, const char* who, const control::ControllerGains& g,
         const tuning::Performance& p) {
    std::printf("%-26s %-9s %5.2f %5.2f %5.0f %5.2f %5.2f | %6s %6s %6s %6s %5s\n", twinName, who,
                g.x.kpDegPerCm(), g.x.kdDegSPerCm(), 1000 * g.estimator.actuationDelayS,
                g.estimator.accelerationNoiseMps2, g.estimator.biasDriftMps2PerRootS,
                bench::figure(p.stepSettlingS, "%.2f").c_str(),
                bench::figure(p.stepOvershootPct, "%.1f").c_str(),
                bench::figure(p.pushSettlingS, "%.2f").c_str(),
                bench::figure(p.holdRmsMm, "%.2f").c_str(), p.fell ? "yes" : "no");
}

}  // namespace

int main() {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    struct Case {
        const char* name;
        twin::TwinParams twin;
        tuning::TuneRequest request;
    };
    Case defaults{"default (asked 1.2 s, 5 %)", {}, {}};
    defaults.request.settlingS = 1.2;
    Case slowCamera{"150 ms latency, 15 fps", {}, {}};
    slowCamera.twin.cameraLatencyS = 0.150;
    slowCamera.twin.cameraFps = 15.0;
    Case slowServos{"200 deg/s, 1.5 deg play", {}, {}};
    slowServos.twin.servoSpeedDegPerS = 200.0;
    slowServos.twin.servoBacklashDeg = 1.5;
    Case fastCamera{"60 fps, 20 ms latency", {}, {}};
    fastCamera.twin.cameraFps = 60.0;
    fastCamera.twin.cameraLatencyS = 0.020;

    std::printf(
        "10 cm step (settling to 5 mm, overshoot), push (settling), hold (RMS), on noise\n"
        "the search never saw (seeds 7-12); the three other twins asked \"as fast as it\n"
        "goes, 5 %% overshoot\". Gains: Kp deg/cm, Kd deg*s/cm; the estimator's prediction\n"
        "ms, acceleration noise m/s^2 and bias drift m/s^2 per root s.\n\n");
    std::printf("%-26s %-9s %5s %5s %5s %5s %5s | %6s %6s %6s %6s %5s\n", "twin", "gains", "Kp",
                "Kd", "pred", "accel", "drift", "step_s", "os_%", "push_s", "hold", "fell");
    for (const Case& c : {defaults, slowCamera, slowServos, fastCamera}) {
        const auto started = std::chrono::steady_clock::now();
        const tuning::TuneResult r = tuning::tuneController(rig, c.twin, c.request);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        row(c.name, "defaults", c.request.current, r.currentMeasured);
        row(c.name, r.met ? "tuned" : "refused", r.chosen.gains, r.measured);
        std::string worse;
        for (const auto& t : r.notBetterOn)
            worse += " " + t;
        std::printf("%-26s %d twin runs in %.1f s%s\n", "", r.twinRuns, seconds,
                    worse.empty() ? "" : ("; not better on:" + worse).c_str());
    }
    return 0;
}
