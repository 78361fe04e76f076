#include "ballplate/tuning/gain_tuner.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "ballplate/common/rolling_ball.hpp"

namespace ballplate::tuning {
namespace {

// The search judges each design on two noise seeds; the result is then checked on a third.
constexpr std::uint64_t kDesignSeeds[] = {1, 2};
constexpr std::uint64_t kCheckSeed = 7;
// The search's grid: damping ratios around the one the overshoot asks for, and design settling
// times from faster than any rig here to slower than any request.
constexpr double kDampingFactors[] = {0.7, 0.85, 1.0, 1.2, 1.45, 1.75};
constexpr double kFastestDesignS = 0.3;
constexpr double kSlowestDesignS = 8.0;
constexpr int kSettlingSteps = 14;
constexpr int kRefineSteps = 4;
// Shortlist: the designs whose step is within this share of the best (off the asked time, or
// slower than the fastest), judged on all three tests.
constexpr double kShortlistShare = 0.10;
constexpr double kFastestShortlistShare = 0.5;
constexpr std::size_t kShortlistSize = 16;
// A request is met when the twin's step settles within this share of the asked time.
constexpr double kSettlingTolerance = 0.20;

// Long enough to see a slow request settle, and whether a fast one stays settled.
double stepDurationFor(const TuneRequest& request) {
    return std::max(8.0, 2.0 * request.settlingS.value_or(0.0) + 2.0);
}

double gridRatio() {
    return std::pow(kSlowestDesignS / kFastestDesignS, 1.0 / (kSettlingSteps - 1));
}

double designSettlingOnGrid(int k) {
    return kFastestDesignS * std::pow(gridRatio(), k);
}

// Runs `work(i)` for i in [0, count) on all cores; reports progress between `from` and `to`.
template <typename Work>
void forEachInParallel(unsigned threadsWanted, int count, const Work& work,
                       const TuneProgress& progress, double from, double to) {
    const int workers = static_cast<int>(
        threadsWanted > 0 ? threadsWanted : std::max(1u, std::thread::hardware_concurrency()));
    std::atomic<int> next{0};
    std::atomic<int> done{0};
    std::atomic<bool> cancelled{false};
    std::exception_ptr failure;
    std::mutex failureMutex;
    auto loop = [&] {
        for (int i = next++; i < count && !cancelled; i = next++) {
            try {
                work(i);
            } catch (...) {
                std::lock_guard lock(failureMutex);
                failure = std::current_exception();
                cancelled = true;
            }
            ++done;
        }
    };
    std::vector<std::thread> threads;
    for (int w = 1; w < workers; ++w)
        threads.emplace_back(loop);
    // This thread works too, and reports: only it calls `progress`, so the caller need not lock.
    for (int i = next++; i < count && !cancelled; i = next++) {
        try {
            work(i);
        } catch (...) {
            std::lock_guard lock(failureMutex);
            failure = std::current_exception();
            cancelled = true;
        }
        ++done;
        if (progress && !progress(from + (to - from) * done / count))
            cancelled = true;
    }
    for (auto& t : threads)
        t.join();
    if (failure)
        std::rethrow_exception(failure);
    if (cancelled)
        throw TuneCancelled();
}

}  // namespace

std::string TuneRequest::validate() const {
    if (settlingS && (!std::isfinite(*settlingS) || *settlingS < 0.2 || *settlingS > 10.0))
        return "settling time must be 0.2..10 s";
    if (!std::isfinite(overshootPct) || overshootPct < 0.0 || overshootPct > 50.0)
        return "overshoot must be 0..50 %";
    return {};
}

control::ControllerGains modelledGains(const twin::TwinParams& twin,
                                       const SecondOrderDesign& design) {
    // A quarter frame smooths the frame-to-frame steps of the estimated rate without adding a
    // lag comparable to the frame itself.
    const double filterS = std::clamp(0.25 / twin.cameraFps, 0.002, 0.05);
    const control::PidGains axis = design.gains(kRollingAccelerationMps2, filterS);
    // No integral: the estimator's bias term cancels a steady offset without the wind-up an
    // integrator has on large steps.
    return {axis, axis, true, twin.linkLatencyS + 0.5 / twin.pwmFrequencyHz + twin.servoResponseS};
}

namespace {

// A design's figures over several noise seeds: the worst of each, so a design that settles on
// one seed and rings on another is judged by the ringing.
Performance worstOf(const Performance& a, const Performance& b) {
    auto later = [](const std::optional<double>& x, const std::optional<double>& y) {
        return x && y ? std::optional<double>(std::max(*x, *y)) : std::nullopt;
    };
    Performance w;
    w.stepSettlingS = later(a.stepSettlingS, b.stepSettlingS);
    w.stepOvershootPct = a.stepOvershootPct || b.stepOvershootPct
                             ? std::optional<double>(std::max(a.stepOvershootPct.value_or(0.0),
                                                              b.stepOvershootPct.value_or(0.0)))
                             : std::nullopt;
    w.pushSettlingS = later(a.pushSettlingS, b.pushSettlingS);
    w.holdRmsMm = later(a.holdRmsMm, b.holdRmsMm);
    w.maxTiltDeg = std::max(a.maxTiltDeg, b.maxTiltDeg);
    w.fell = a.fell || b.fell;
    return w;
}

}  // namespace

TuneResult tuneController(const config::RigConfig& rig, const twin::TwinParams& twin,
                          const TuneRequest& request, const TuneProgress& progress) {
    if (auto problem = request.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    if (auto problem = twin.validate(); !problem.empty())
        throw std::invalid_argument("twin: " + problem);
    TuneResult result;
    const double zeta0 = dampingRatioForOvershoot(request.overshootPct);
    result.analytic = designForSettling(zeta0, request.settlingS.value_or(kFastestDesignS));
    double stepDurationS = stepDurationFor(request);

    auto candidateFor = [&](double zeta, double settlingS) {
        Candidate c;
        c.design = designForSettling(zeta, settlingS);
        c.gains = modelledGains(twin, c.design);
        return c;
    };
    auto measure = [&](Candidate& c, const Tests& tests) {
        Performance worst;
        for (std::size_t k = 0; k < std::size(kDesignSeeds); ++k) {
            const Performance p =
                measurePerformance(rig, twin, c.gains, kDesignSeeds[k], tests, stepDurationS);
            worst = k == 0 ? p : worstOf(worst, p);
        }
        if (tests.step) {
            c.performance.stepSettlingS = worst.stepSettlingS;
            c.performance.stepOvershootPct = worst.stepOvershootPct;
        }
        if (tests.push)
            c.performance.pushSettlingS = worst.pushSettlingS;
        if (tests.hold)
            c.performance.holdRmsMm = worst.holdRmsMm;
        c.performance.maxTiltDeg = std::max(c.performance.maxTiltDeg, worst.maxTiltDeg);
        c.performance.fell = c.performance.fell || worst.fell;
    };
    auto runAll = [&](std::vector<Candidate>& candidates, const Tests& tests, double from,
                      double to) {
        forEachInParallel(
            request.threads, static_cast<int>(candidates.size()),
            [&](int i) { measure(candidates[i], tests); }, progress, from, to);
        const int perSeed = int(tests.step) + int(tests.push) + int(tests.hold);
        result.twinRuns += static_cast<int>(candidates.size() * std::size(kDesignSeeds)) * perSeed;
    };
    auto stepOk = [&](const Candidate& c) {
        return !c.performance.fell && c.performance.stepSettlingS &&
               c.performance.stepOvershootPct.value_or(0.0) <= request.overshootPct;
    };
    // How far a step is from the request: off the asked time, or slower than the fastest.
    auto stepMiss = [&](const Candidate& c) {
        const double s = *c.performance.stepSettlingS;
        return request.settlingS ? std::abs(s - *request.settlingS) / *request.settlingS : s;
    };
    auto byStep = [&](const Candidate& a, const Candidate& b) { return stepMiss(a) < stepMiss(b); };

    // 1. The grid: dampings around ζ0 by design settling times, the step only.
    std::vector<Candidate> grid;
    for (double factor : kDampingFactors) {
        const double zeta = std::clamp(zeta0 * factor, 0.3, 2.5);
        for (int k = 0; k < kSettlingSteps; ++k)
            grid.push_back(candidateFor(zeta, designSettlingOnGrid(k)));
    }
    runAll(grid, {true, false, false}, 0.0, 0.4);
    std::vector<Candidate> usable;
    std::copy_if(grid.begin(), grid.end(), std::back_inserter(usable), stepOk);
    if (usable.empty()) {
        // A rig that only settles slowly: give every design twice as long.
        stepDurationS *= 2.0;
        runAll(grid, {true, false, false}, 0.4, 0.5);
        std::copy_if(grid.begin(), grid.end(), std::back_inserter(usable), stepOk);
    }
    if (usable.empty()) {
        std::ostringstream why;
        why << "no design the search tried settles a 10 cm step on this twin within "
            << stepDurationS << " s with at most " << request.overshootPct << " % overshoot";
        result.refusal = why.str();
        result.currentMeasured =
            measurePerformance(rig, twin, request.current, kCheckSeed, {}, stepDurationS);
        return result;
    }
    std::sort(usable.begin(), usable.end(), byStep);

    // 2. Refine round the best: finer in settling time and damping (the grid is coarse there).
    const Candidate& bestOnGrid = usable.front();
    const double zetaBest = bestOnGrid.design.dampingRatio;
    const double tBest = bestOnGrid.design.settlingS();
    std::vector<Candidate> refined;
    for (double dz : {0.92, 1.0, 1.08}) {
        for (int k = 0; k < kRefineSteps; ++k) {
            const double f = std::pow(gridRatio(), -1.0 + 2.0 * (k + 0.5) / kRefineSteps);
            refined.push_back(candidateFor(std::clamp(zetaBest * dz, 0.3, 2.5), tBest * f));
        }
    }
    runAll(refined, {true, false, false}, 0.5, 0.65);
    std::copy_if(refined.begin(), refined.end(), std::back_inserter(usable), stepOk);
    std::sort(usable.begin(), usable.end(), byStep);

    // 3. The shortlist, the designs whose step is about as good, is judged on push and hold.
    const double bestMiss = stepMiss(usable.front());
    std::vector<Candidate> shortlist;
    for (const auto& c : usable) {
        const double allowed = request.settlingS ? bestMiss + kShortlistShare
                                                 : bestMiss * (1.0 + kFastestShortlistShare);
        if (stepMiss(c) <= allowed && shortlist.size() < kShortlistSize)
            shortlist.push_back(c);
    }
    Candidate current;
    current.gains = request.current;
    shortlist.push_back(current);
    runAll(shortlist, {true, true, true}, 0.65, 0.9);
    current = shortlist.back();
    shortlist.pop_back();
    double bestStep = 1e9, bestPush = 1e9, bestHold = 1e9;
    for (const auto& c : shortlist) {
        if (c.performance.fell || !c.performance.pushSettlingS || !c.performance.holdRmsMm)
            continue;
        bestStep = std::min(bestStep, *c.performance.stepSettlingS);
        bestPush = std::min(bestPush, *c.performance.pushSettlingS);
        bestHold = std::min(bestHold, *c.performance.holdRmsMm);
    }
    auto noWorse = [](const std::optional<double>& mine, const std::optional<double>& theirs) {
        return mine && (!theirs || *mine <= *theirs);
    };
    auto beatsCurrent = [&](const Candidate& c) {
        const Performance& p = c.performance;
        const Performance& q = current.performance;
        return noWorse(p.stepSettlingS, q.stepSettlingS) &&
               noWorse(p.pushSettlingS, q.pushSettlingS) && noWorse(p.holdRmsMm, q.holdRmsMm);
    };
    const bool anyBeats = std::any_of(shortlist.begin(), shortlist.end(), beatsCurrent);
    const Candidate* chosen = nullptr;
    double chosenScore = 1e18;
    for (const auto& c : shortlist) {
        if (c.performance.fell || !c.performance.pushSettlingS || !c.performance.holdRmsMm)
            continue;
        if (anyBeats && !beatsCurrent(c))
            continue;
        // Push settling and hold RMS weigh equally, each against the shortlist's best; so does
        // the step when the request is "as fast as it goes".
        double score = *c.performance.pushSettlingS / std::max(bestPush, 1e-3) +
                       *c.performance.holdRmsMm / std::max(bestHold, 1e-6);
        if (!request.settlingS)
            score += *c.performance.stepSettlingS / std::max(bestStep, 1e-3);
        if (score < chosenScore) {
            chosenScore = score;
            chosen = &c;
        }
    }
    if (!chosen)
        chosen = &shortlist.front();
    result.chosen = *chosen;
    result.predicted = chosen->performance;
    const Performance& q = current.performance;
    if (!noWorse(chosen->performance.stepSettlingS, q.stepSettlingS))
        result.notBetterOn.push_back("step");
    if (!noWorse(chosen->performance.pushSettlingS, q.pushSettlingS))
        result.notBetterOn.push_back("push");
    if (!noWorse(chosen->performance.holdRmsMm, q.holdRmsMm))
        result.notBetterOn.push_back("hold");

    // 4. The same design on noise the search never saw, and the verdict.
    result.measured = measurePerformance(rig, twin, chosen->gains, kCheckSeed, {}, stepDurationS);
    result.currentMeasured =
        measurePerformance(rig, twin, request.current, kCheckSeed, {}, stepDurationS);
    result.twinRuns += 6;
    if (progress && !progress(1.0))
        throw TuneCancelled();
    const double reached = *chosen->performance.stepSettlingS;
    if (request.settlingS && reached > (1.0 + kSettlingTolerance) * *request.settlingS) {
        std::ostringstream why;
        why.precision(3);
        why << "this rig cannot settle a 10 cm step in " << *request.settlingS << " s with at most "
            << request.overshootPct << " % overshoot: the fastest the twin reached is " << reached
            << " s with " << chosen->performance.stepOvershootPct.value_or(0.0) << " % overshoot";
        result.refusal = why.str();
        return result;
    }
    result.met = true;
    return result;
}

}  // namespace ballplate::tuning
