#include "ballplate/tuning/clicked_step.hpp"

#include <algorithm>
#include <numeric>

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
    const int phases = std::max(1, phasesPerSeed);
    ClickedStep figures;
    std::vector<double> settlings;
    bool allSettled = true;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        for (int k = 0; k < phases; ++k) {
            const double phase =
                phases > 1 ? static_cast<double>(k) / phases
                           : static_cast<double>(i % kPhasesAcrossSeeds) / kPhasesAcrossSeeds;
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
    const std::size_t runs = seeds.size() * phases;
    if (runs > 0)
        figures.meanOvershootPct /= runs;
    if (allSettled && !settlings.empty()) {
        figures.settlingS = *std::max_element(settlings.begin(), settlings.end());
        figures.typicalSettlingS = median(settlings);
        figures.meanSettlingS =
            std::accumulate(settlings.begin(), settlings.end(), 0.0) / settlings.size();
    }
    return figures;
}

}  // namespace ballplate::tuning
