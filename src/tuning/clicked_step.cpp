#include "ballplate/tuning/clicked_step.hpp"

#include <algorithm>

#include "ballplate/common/median.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"

namespace ballplate::tuning {
namespace {

constexpr int kPhasesAcrossSeeds = 4;

}  // namespace

twin::Scenario clickedStepTest(const twin::TwinParams& twin, std::uint64_t seed, double framePhase,
                               double leadS, double afterS, double heldS) {
    twin::Scenario s = twin::builtinScenario("held-step");
    s.twin = twin;
    s.seed = seed;
    const double clickS = heldS + framePhase / twin.cameraFps;
    s.setpoints.back().timeS = clickS + leadS;
    s.durationS = clickS + leadS + afterS;
    return s;
}

ClickedStep measureClickedStep(const config::RigConfig& rig, const twin::TwinParams& twin,
                               const control::ControllerGains& gains,
                               const std::vector<std::uint64_t>& seeds, int phasesPerSeed,
                               double afterS, double heldS) {
    const double leadS = gains.estimator.actuationDelayS;
    ClickedStep figures;
    std::vector<double> settlings;
    bool allSettled = true;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        for (int k = 0; k < std::max(1, phasesPerSeed); ++k) {
            const double phase = phasesPerSeed > 1 ? static_cast<double>(k) / phasesPerSeed
                                                   : static_cast<double>(i % kPhasesAcrossSeeds) /
                                                         kPhasesAcrossSeeds;
            const twin::Scenario s = clickedStepTest(twin, seeds[i], phase, leadS, afterS, heldS);
            const twin::RunMetrics m = twin::computeMetrics(twin::runClosedLoop(rig, s, gains), s);
            figures.fell = figures.fell || m.fell;
            const double overshootPct = m.overshootPct.value_or(0.0);
            figures.overshootPct = std::max(figures.overshootPct, overshootPct);
            figures.meanOvershootPct += overshootPct;
            // The metrics count from the schedule's change, the lead after the click.
            if (m.settlingS && !m.fell)
                settlings.push_back(*m.settlingS + leadS);
            else
                allSettled = false;
        }
    }
    const int runs = static_cast<int>(seeds.size()) * std::max(1, phasesPerSeed);
    if (runs > 0)
        figures.meanOvershootPct /= runs;
    if (allSettled && !settlings.empty()) {
        figures.settlingS = *std::max_element(settlings.begin(), settlings.end());
        figures.typicalSettlingS = median(settlings);
        double sum = 0.0;
        for (double t : settlings)
            sum += t;
        figures.meanSettlingS = sum / settlings.size();
    }
    return figures;
}

}  // namespace ballplate::tuning
