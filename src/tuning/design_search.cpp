#include "design_search.hpp"

#include "parallel_runs.hpp"

namespace ballplate::tuning {

std::vector<Candidate> withMoves(std::vector<Candidate> lot, double tiltRad) {
    for (auto& c : lot) {
        c.gains.moveTiltPerLoopDelayRad = tiltRad;
        c.performance = {};
    }
    return lot;
}

void DesignSearch::run(std::vector<Candidate>& candidates, const Tests& tests, double from,
                       double to) {
    forEachInParallel(
        request_.threads, static_cast<int>(candidates.size()),
        [&](int i) { merge(candidates[i], tests); }, progress_, from, to);
    const int perSeed = int(tests.step) + int(tests.push) + int(tests.hold) + int(tests.plainStep) +
                        2 * int(tests.paths);
    twinRuns += static_cast<int>(candidates.size() * kDesignSeeds.size()) * perSeed;
}

void DesignSearch::merge(Candidate& c, const Tests& tests) const {
    const Performance p =
        measureOverSeeds(rig_, twin_, c.gains, kDesignSeeds, tests, stepDurationS);
    if (tests.step) {
        c.performance.stepSettlingS = p.stepSettlingS;
        c.performance.typicalStepSettlingS = p.typicalStepSettlingS;
        c.performance.stepOvershootPct = p.stepOvershootPct;
        c.performance.typicalStepOvershootPct = p.typicalStepOvershootPct;
    }
    if (tests.plainStep) {
        c.performance.plainStepSettlingS = p.plainStepSettlingS;
        c.performance.typicalPlainStepSettlingS = p.typicalPlainStepSettlingS;
        c.performance.plainStepOvershootPct = p.plainStepOvershootPct;
        c.performance.typicalPlainStepOvershootPct = p.typicalPlainStepOvershootPct;
    }
    if (tests.push)
        c.performance.pushSettlingS = p.pushSettlingS;
    if (tests.hold)
        c.performance.holdRmsMm = p.holdRmsMm;
    c.performance.maxTiltDeg = std::max(c.performance.maxTiltDeg, p.maxTiltDeg);
    c.performance.fell = c.performance.fell || p.fell;
}

}  // namespace ballplate::tuning
