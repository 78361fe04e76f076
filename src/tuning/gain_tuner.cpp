#include "ballplate/tuning/gain_tuner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/rolling_ball.hpp"
#include "parallel_runs.hpp"

namespace ballplate::tuning {
namespace {

// The search judges each design on three noise seeds; the result is then measured on six others
// (the hold's RMS scatters from seed to seed), and so are the gains in use, for the comparison
// the operator sees.
const std::vector<std::uint64_t> kDesignSeeds = {1, 2, 3};
const std::vector<std::uint64_t> kCheckSeeds = {7, 8, 9, 10, 11, 12};
// The grid: damping ratios around the one the overshoot asks for, by design settling times
// from faster than any rig here to slower than any request.
constexpr double kDampingFactors[] = {0.7, 0.85, 1.0, 1.2, 1.45, 1.75};
constexpr double kFastestDesignS = 0.3;
constexpr double kSlowestDesignS = 12.0;
constexpr int kSettlingSteps = 14;
constexpr int kRefineSteps = 4;
// The shortlist: designs whose step is within this of the best (off the asked time, or slower
// than the fastest), judged on all three tests.
constexpr double kShortlistShare = 0.05;
constexpr double kFastestShortlistShare = 0.5;
constexpr std::size_t kShortlistSize = 16;
// The estimator is then retuned for the best few: how much unmodelled acceleration it expects
// (low: it trusts the model and smooths noise; high: it follows a push sooner) and how fast it
// lets the plate's offset drift (high: a push's error leaves the offset sooner).
constexpr std::size_t kRetuned = 6;
constexpr double kAccelerationNoises[] = {0.03, 0.05, 0.1, 0.2};
constexpr double kBiasDrifts[] = {0.03, 0.05, 0.1};
// A design holds better than the gains in use when its hold RMS is under this share of theirs.
constexpr double kHoldMargin = 0.95;
// A request is met when the twin's step settles within this share of the asked time.
constexpr double kSettlingTolerance = 0.20;

// Long enough to see a slow request settle, and whether a fast one stays settled.
double stepDurationFor(const TuneRequest& request) {
    return std::max(8.0, 2.0 * request.settlingS.value_or(0.0) + 2.0);
}

double gridRatio() {
    return std::pow(kSlowestDesignS / kFastestDesignS, 1.0 / (kSettlingSteps - 1));
}

bool noWorse(const std::optional<double>& mine, const std::optional<double>& theirs) {
    return mine && (!theirs || *mine <= *theirs);
}

// What one search keeps: the request, the model and the counters.
class Search {
  public:
    Search(const config::RigConfig& rig, const twin::TwinParams& twin, const TuneRequest& request,
           const TuneProgress& progress)
        : rig_(rig), twin_(twin), request_(request), progress_(progress) {}

    double stepDurationS = 0.0;
    int twinRuns = 0;

    Candidate candidate(double zeta, double settlingS) const {
        Candidate c;
        c.design = designForSettling(std::clamp(zeta, 0.3, 2.5), settlingS);
        c.gains = modelledGains(twin_, c.design);
        return c;
    }

    // Measures `tests` of every candidate on the design seeds, on all threads.
    void run(std::vector<Candidate>& candidates, const Tests& tests, double from, double to) {
        forEachInParallel(
            request_.threads, static_cast<int>(candidates.size()),
            [&](int i) { merge(candidates[i], tests); }, progress_, from, to);
        const int perSeed = int(tests.step) + int(tests.push) + int(tests.hold);
        twinRuns += static_cast<int>(candidates.size() * kDesignSeeds.size()) * perSeed;
    }

    // The search keeps a point of overshoot in hand: on noise it has not seen a design's
    // overshoot varies by about that much, and past 5 % a 10 cm step leaves the 5 mm band
    // again, which doubles its settling time.
    bool stepOk(const Candidate& c) const {
        const double limit = std::max(0.5 * request_.overshootPct, request_.overshootPct - 1.0);
        return !c.performance.fell && c.performance.stepSettlingS &&
               c.performance.stepOvershootPct.value_or(0.0) <= limit;
    }
    // How far a step is from the request: off the asked time (a share), or its settling time.
    double stepMiss(const Candidate& c) const {
        const double s = *c.performance.stepSettlingS;
        return request_.settlingS ? std::abs(s - *request_.settlingS) / *request_.settlingS : s;
    }
    bool closeToBest(const Candidate& c, double bestMiss) const {
        return stepOk(c) &&
               stepMiss(c) <= (request_.settlingS ? bestMiss + kShortlistShare
                                                  : bestMiss * (1.0 + kFastestShortlistShare));
    }

  private:
    void merge(Candidate& c, const Tests& tests) const {
        const Performance p =
            measureOverSeeds(rig_, twin_, c.gains, kDesignSeeds, tests, stepDurationS);
        if (tests.step) {
            c.performance.stepSettlingS = p.stepSettlingS;
            c.performance.stepOvershootPct = p.stepOvershootPct;
        }
        if (tests.push)
            c.performance.pushSettlingS = p.pushSettlingS;
        if (tests.hold)
            c.performance.holdRmsMm = p.holdRmsMm;
        c.performance.maxTiltDeg = std::max(c.performance.maxTiltDeg, p.maxTiltDeg);
        c.performance.fell = c.performance.fell || p.fell;
    }

    const config::RigConfig& rig_;
    const twin::TwinParams& twin_;
    const TuneRequest& request_;
    const TuneProgress& progress_;
};

bool complete(const Candidate& c) {
    return !c.performance.fell && c.performance.stepSettlingS && c.performance.pushSettlingS &&
           c.performance.holdRmsMm;
}

// Push settling and hold RMS together, each against the best of the lot (and the step too when
// the request is "as fast as it goes"): lower is better.
class Scorer {
  public:
    Scorer(const std::vector<Candidate>& lot, bool fastest) : fastest_(fastest) {
        for (const auto& c : lot) {
            if (!complete(c))
                continue;
            step_ = std::min(step_, *c.performance.stepSettlingS);
            push_ = std::min(push_, *c.performance.pushSettlingS);
            hold_ = std::min(hold_, *c.performance.holdRmsMm);
        }
    }
    double operator()(const Candidate& c) const {
        if (!complete(c))
            return 1e18;
        double score = *c.performance.pushSettlingS / std::max(push_, 1e-3) +
                       *c.performance.holdRmsMm / std::max(hold_, 1e-6);
        if (fastest_)
            score += *c.performance.stepSettlingS / std::max(step_, 1e-3);
        return score;
    }

  private:
    bool fastest_;
    double step_ = 1e9, push_ = 1e9, hold_ = 1e9;
};

bool beats(const Candidate& c, const Candidate& current) {
    const Performance& p = c.performance;
    const Performance& q = current.performance;
    // The hold's RMS scatters by a few hundredths of a millimetre from seed to seed: better
    // counts only beyond that, or noise picks the design that seems to hold as well.
    const std::optional<double> heldWithMargin =
        q.holdRmsMm ? std::optional<double>(kHoldMargin * *q.holdRmsMm) : std::nullopt;
    return noWorse(p.stepSettlingS, q.stepSettlingS) && noWorse(p.pushSettlingS, q.pushSettlingS) &&
           noWorse(p.holdRmsMm, heldWithMargin);
}

// Whether a complete candidate is no worse than `current` on step, push and hold.
bool anyBeats(const std::vector<Candidate>& candidates, const Candidate& current) {
    return std::any_of(candidates.begin(), candidates.end(),
                       [&](const auto& c) { return complete(c) && beats(c, current); });
}

// The best-scoring complete candidate; among those no worse than `current` on step, push and
// hold if there are any. Null if none is complete.
const Candidate* choose(const std::vector<Candidate>& candidates, const Candidate& current,
                        bool fastest) {
    const Scorer score(candidates, fastest);
    const bool someBeat = anyBeats(candidates, current);
    const Candidate* chosen = nullptr;
    for (const auto& c : candidates) {
        if (!complete(c) || (someBeat && !beats(c, current)))
            continue;
        if (!chosen || score(c) < score(*chosen))
            chosen = &c;
    }
    return chosen;
}

}  // namespace

std::string TuneRequest::validate() const {
    if (settlingS && (!std::isfinite(*settlingS) || *settlingS < 0.2 || *settlingS > 10.0))
        return "settling time must be 0.2..10 s";
    if (!std::isfinite(overshootPct) || overshootPct < 0.0 || overshootPct > 50.0)
        return "overshoot must be 0..50 %";
    if (auto problem = current.validate(); !problem.empty())
        return "gains in use: " + problem;
    return {};
}

control::ControllerGains modelledGains(const twin::TwinParams& twin,
                                       const SecondOrderDesign& design) {
    // A quarter frame smooths the frame-to-frame steps of the estimated rate without adding a
    // lag comparable to the frame itself; never under 20 ms, or a fast camera's noise reaches
    // the plate: at 60 fps a 4 ms filter held 0.62 mm where 20 ms held 0.46.
    const double filterS = std::clamp(0.25 / twin.cameraFps, 0.020, 0.05);
    const control::PidGains axis = design.gains(kRollingAccelerationMps2, filterS);
    // No integral: the estimator's bias term cancels a steady offset without the wind-up an
    // integrator has on large steps.
    control::EstimatorTuning estimator;
    estimator.actuationDelayS = twin.linkLatencyS + 0.5 / twin.pwmFrequencyHz + twin.servoResponseS;
    return {axis, axis, true, estimator};
}

namespace {

TuneResult searchGains(const config::RigConfig& rig, const twin::TwinParams& twin,
                       const TuneRequest& request, const TuneProgress& progress) {
    if (auto problem = request.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    if (auto problem = twin.validate(); !problem.empty())
        throw std::invalid_argument("twin: " + problem);
    TuneResult result;
    const double zeta0 = dampingRatioForOvershoot(request.overshootPct);
    result.analytic = designForSettling(zeta0, request.settlingS.value_or(kFastestDesignS));
    Search search(rig, twin, request, progress);
    search.stepDurationS = stepDurationFor(request);
    auto finishWith = [&](TuneResult& r) -> TuneResult& {
        r.currentMeasured =
            measureOverSeeds(rig, twin, request.current, kCheckSeeds, {}, search.stepDurationS);
        r.twinRuns = search.twinRuns + 3 * static_cast<int>(kCheckSeeds.size());
        return r;
    };

    // 1. The grid, the step only.
    std::vector<Candidate> grid;
    for (double factor : kDampingFactors) {
        for (int k = 0; k < kSettlingSteps; ++k)
            grid.push_back(
                search.candidate(zeta0 * factor, kFastestDesignS * std::pow(gridRatio(), k)));
    }
    search.run(grid, {true, false, false}, 0.0, 0.35);
    auto usableOf = [&](const std::vector<Candidate>& all) {
        std::vector<Candidate> usable;
        std::copy_if(all.begin(), all.end(), std::back_inserter(usable),
                     [&](const Candidate& c) { return search.stepOk(c); });
        return usable;
    };
    std::vector<Candidate> usable = usableOf(grid);
    if (usable.empty()) {
        // A rig that only settles slowly: give every design twice as long.
        search.stepDurationS *= 2.0;
        search.run(grid, {true, false, false}, 0.35, 0.45);
        usable = usableOf(grid);
    }
    if (usable.empty()) {
        std::ostringstream why;
        why << "no design the search tried settles a 10 cm step on this twin within "
            << search.stepDurationS << " s with at most " << request.overshootPct << " % overshoot";
        result.refusal = why.str();
        return finishWith(result);
    }
    auto byStep = [&](const Candidate& a, const Candidate& b) {
        return search.stepMiss(a) < search.stepMiss(b);
    };
    std::sort(usable.begin(), usable.end(), byStep);

    // 2. Finer in settling time and damping round the best (the grid is coarse there).
    const SecondOrderDesign best = usable.front().design;
    std::vector<Candidate> refined;
    for (double dz : {0.92, 1.0, 1.08}) {
        for (int k = 0; k < kRefineSteps; ++k) {
            const double f = std::pow(gridRatio(), -1.0 + 2.0 * (k + 0.5) / kRefineSteps);
            refined.push_back(search.candidate(best.dampingRatio * dz, best.settlingS() * f));
        }
    }
    search.run(refined, {true, false, false}, 0.45, 0.5);
    for (auto& c : usableOf(refined))
        usable.push_back(c);
    std::sort(usable.begin(), usable.end(), byStep);

    // 3. The shortlist, and the gains in use beside it, on push and hold too.
    const double bestMiss = search.stepMiss(usable.front());
    std::vector<Candidate> shortlist;
    for (const auto& c : usable) {
        if (search.closeToBest(c, bestMiss) && shortlist.size() < kShortlistSize)
            shortlist.push_back(c);
    }
    Candidate current;
    current.gains = request.current;
    shortlist.push_back(current);
    search.run(shortlist, {false, true, true}, 0.5, 0.65);
    current = shortlist.back();
    shortlist.pop_back();
    {
        std::vector<Candidate> gainsInUse{current};
        search.run(gainsInUse, {true, false, false}, 0.65, 0.66);
        current = gainsInUse.front();
    }

    // 4. The estimator retuned for the best few of the shortlist.
    std::vector<Candidate> ranked = shortlist;
    const Scorer score(ranked, !request.settlingS);
    std::stable_sort(ranked.begin(), ranked.end(),
                     [&](const Candidate& a, const Candidate& b) { return score(a) < score(b); });
    std::vector<Candidate> retuned;
    for (std::size_t i = 0; i < std::min(kRetuned, ranked.size()); ++i) {
        for (double noise : kAccelerationNoises) {
            for (double drift : kBiasDrifts) {
                Candidate c = ranked[i];
                if (c.gains.estimator.accelerationNoiseMps2 == noise &&
                    c.gains.estimator.biasDriftMps2PerRootS == drift)
                    continue;
                c.gains.estimator.accelerationNoiseMps2 = noise;
                c.gains.estimator.biasDriftMps2PerRootS = drift;
                c.performance = {};
                retuned.push_back(c);
            }
        }
    }
    search.run(retuned, {true, true, true}, 0.66, 0.95);
    for (const auto& c : retuned) {
        if (search.closeToBest(c, bestMiss))
            shortlist.push_back(c);
    }

    // 5. Asked for the fastest, when nothing beats the gains in use everywhere (a twin they
    // already hold well), the slower designs that still step sooner than they do get their
    // chance on push and hold. (A settling time asked keeps the designs near it.)
    if (!anyBeats(shortlist, current) && !request.settlingS && current.performance.stepSettlingS) {
        std::vector<Candidate> slower;
        for (const auto& c : usable) {
            if (!search.closeToBest(c, bestMiss) &&
                *c.performance.stepSettlingS <= *current.performance.stepSettlingS &&
                slower.size() < kShortlistSize)
                slower.push_back(c);
        }
        search.run(slower, {false, true, true}, 0.95, 0.97);
        shortlist.insert(shortlist.end(), slower.begin(), slower.end());
    }

    const Candidate* chosen = choose(shortlist, current, !request.settlingS);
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

    // 6. The chosen design on noise the search never saw, and the verdict.
    result.measured =
        measureOverSeeds(rig, twin, chosen->gains, kCheckSeeds, {}, search.stepDurationS);
    finishWith(result);
    result.twinRuns += 3 * static_cast<int>(kCheckSeeds.size());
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

}  // namespace

TuneResult tuneController(const config::RigConfig& rig, const twin::TwinParams& twin,
                          const TuneRequest& request, const TuneProgress& progress) {
    TuneResult result = searchGains(rig, twin, request, progress);
    std::ostringstream text;
    text.precision(3);
    const auto& gains = result.chosen.gains.x;
    if (result.met)
        text << "gains designed: Kp " << gains.kpDegPerCm() << " deg/cm, Kd " << gains.kdDegSPerCm()
             << " deg*s/cm; the step settles in " << result.measured.stepSettlingS.value_or(-1.0)
             << " s on unseen noise (" << result.twinRuns << " twin runs)";
    else
        text << "refused: " << result.refusal;
    common::logEvent(result.met ? common::LogLevel::Info : common::LogLevel::Warning, "tuning",
                     text.str());
    return result;
}

}  // namespace ballplate::tuning
