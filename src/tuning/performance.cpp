#include "ballplate/tuning/performance.hpp"

#include <algorithm>

#include "ballplate/common/median.hpp"

#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"

namespace ballplate::tuning {
namespace {

twin::Scenario onTwin(twin::Scenario scenario, const twin::TwinParams& twin, std::uint64_t seed) {
    scenario.twin = twin;
    scenario.seed = seed;
    return scenario;
}

}  // namespace

// The same shapes as the shipped "step", "push" and "hold" scenarios, so a tuning's figures
// and `ballplate sim`'s can be compared.
twin::Scenario stepTest(const twin::TwinParams& twin, std::uint64_t seed, double durationS,
                        bool planned) {
    twin::Scenario scenario = twin::builtinScenario("step");
    scenario.durationS = durationS;
    scenario.plannedMoves = planned;
    return onTwin(scenario, twin, seed);
}

twin::Scenario pushTest(const twin::TwinParams& twin, std::uint64_t seed) {
    return onTwin(twin::builtinScenario("push"), twin, seed);
}

twin::Scenario holdTest(const twin::TwinParams& twin, std::uint64_t seed) {
    return onTwin(twin::builtinScenario("hold"), twin, seed);
}

Performance measurePerformance(const config::RigConfig& rig, const twin::TwinParams& twin,
                               const control::ControllerGains& gains, std::uint64_t seed,
                               const Tests& tests, double stepDurationS) {
    Performance performance;
    auto run = [&](const twin::Scenario& scenario) {
        const twin::SimRun simRun = twin::runClosedLoop(rig, scenario, gains);
        const twin::RunMetrics metrics = twin::computeMetrics(simRun, scenario);
        performance.maxTiltDeg = std::max(performance.maxTiltDeg, metrics.maxTiltDeg);
        performance.fell = performance.fell || metrics.fell;
        return metrics;
    };
    if (tests.step) {
        const twin::RunMetrics m = run(stepTest(twin, seed, stepDurationS));
        performance.stepSettlingS = performance.typicalStepSettlingS = m.settlingS;
        performance.stepOvershootPct = performance.typicalStepOvershootPct = m.overshootPct;
    }
    if (tests.plainStep) {
        const twin::RunMetrics m = run(stepTest(twin, seed, stepDurationS, false));
        performance.plainStepSettlingS = performance.typicalPlainStepSettlingS = m.settlingS;
        performance.plainStepOvershootPct = performance.typicalPlainStepOvershootPct =
            m.overshootPct;
    }
    if (tests.push)
        performance.pushSettlingS = run(pushTest(twin, seed)).settlingS;
    if (tests.hold)
        performance.holdRmsMm = run(holdTest(twin, seed)).rmsMm;
    if (tests.paths) {
        for (const char* name : {"circle", "sequence"}) {
            twin::Scenario path = twin::builtinScenario(name);
            run(onTwin(path, twin, seed));
        }
        performance.pathsRan = true;
    }
    return performance;
}

Performance acrossSeeds(const std::vector<Performance>& perSeed) {
    Performance all;
    if (perSeed.empty())
        return all;
    auto worst = [&](auto field) -> std::optional<double> {
        double value = 0.0;
        for (const auto& p : perSeed) {
            if (!(p.*field))
                return std::nullopt;
            value = std::max(value, *(p.*field));
        }
        return value;
    };
    auto mean = [&](auto field) -> std::optional<double> {
        double sum = 0.0;
        for (const auto& p : perSeed) {
            if (!(p.*field))
                return std::nullopt;
            sum += *(p.*field);
        }
        return sum / perSeed.size();
    };
    all.stepSettlingS = worst(&Performance::stepSettlingS);
    all.stepOvershootPct = worst(&Performance::stepOvershootPct);
    all.plainStepSettlingS = worst(&Performance::plainStepSettlingS);
    auto middle = [&](auto field) -> std::optional<double> {
        std::vector<double> values;
        for (const auto& p : perSeed) {
            if (!(p.*field))
                return std::nullopt;
            values.push_back(*(p.*field));
        }
        return median(values);
    };
    all.typicalStepSettlingS = middle(&Performance::stepSettlingS);
    all.typicalPlainStepSettlingS = middle(&Performance::plainStepSettlingS);
    all.plainStepOvershootPct = worst(&Performance::plainStepOvershootPct);
    all.typicalStepOvershootPct = middle(&Performance::stepOvershootPct);
    all.typicalPlainStepOvershootPct = middle(&Performance::plainStepOvershootPct);
    all.pushSettlingS = mean(&Performance::pushSettlingS);
    all.holdRmsMm = mean(&Performance::holdRmsMm);
    all.pathsRan = true;
    for (const auto& p : perSeed) {
        all.pathsRan = all.pathsRan && p.pathsRan;
        all.maxTiltDeg = std::max(all.maxTiltDeg, p.maxTiltDeg);
        all.fell = all.fell || p.fell;
    }
    return all;
}

Performance measureOverSeeds(const config::RigConfig& rig, const twin::TwinParams& twin,
                             const control::ControllerGains& gains,
                             const std::vector<std::uint64_t>& seeds, const Tests& tests,
                             double stepDurationS) {
    std::vector<Performance> perSeed;
    for (std::uint64_t seed : seeds)
        perSeed.push_back(measurePerformance(rig, twin, gains, seed, tests, stepDurationS));
    return acrossSeeds(perSeed);
}

}  // namespace ballplate::tuning
