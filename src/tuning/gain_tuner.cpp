#include "ballplate/tuning/gain_tuner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/common/units.hpp"
#include "candidate_ranking.hpp"
#include "design_search.hpp"

namespace ballplate::tuning {
namespace {

// The grid: damping ratios around the one the overshoot asks for, by design settling times
// from faster than any rig here to slower than any request.
constexpr double kDampingFactors[] = {0.7, 0.85, 1.0, 1.2, 1.45, 1.75};
constexpr double kFastestDesignS = 0.3;
constexpr double kSlowestDesignS = 12.0;
constexpr int kSettlingSteps = 14;
constexpr int kRefineSteps = 4;
// The shortlist's size.
constexpr std::size_t kShortlistSize = 16;
// The estimator is then retuned for the best few: how much unmodelled acceleration it expects
// (low: it trusts the model and smooths noise; high: it follows a push sooner) and how fast it
// lets the plate's offset drift (high: a push's error leaves the offset sooner).
constexpr std::size_t kRetuned = 6;
// A slow camera wants a fast drift: the bias term then takes up what the model misses over the
// long prediction (rolling loss, the servos' lag), which otherwise overshoots a planned step.
constexpr double kAccelerationNoises[] = {0.03, 0.1, 0.3};
constexpr double kBiasDrifts[] = {0.03, 0.05, 0.1, 0.2, 0.4};
// The grid's second pass, when no design settles with the estimator's defaults.
constexpr double kFastDriftNoise = 0.1;
constexpr double kFastDrift = 0.2;
// Then gentler moves (the tilt's turn per loop delay, 6° by default): on a slow camera with
// play the move's own turn, not the gains, decides the overshoot.
constexpr double kGentlerMoveTiltsDeg[] = {4.0, 2.5, 1.5};
// A request is met when the twin's step settles within this share of the asked time.
constexpr double kSettlingTolerance = 0.20;
// How many of the best designs are checked on fresh noise, in order, before the gains in use.
constexpr std::size_t kValidated = 4;

// Long enough to see a slow request settle, and whether a fast one stays settled.
double stepDurationFor(const TuneRequest& request) {
    return std::max(8.0, 2.0 * request.settlingS.value_or(0.0) + 2.0);
}

double gridRatio() {
    return std::pow(kSlowestDesignS / kFastestDesignS, 1.0 / (kSettlingSteps - 1));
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

const std::vector<std::uint64_t>& checkSeeds() {
    return kCheckSeeds;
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
    const bool fastest = !request.settlingS;
    const double zeta0 = dampingRatioForOvershoot(request.overshootPct);
    result.analytic = designForSettling(zeta0, request.settlingS.value_or(kFastestDesignS));
    DesignSearch search(rig, twin, request, progress);
    search.stepDurationS = stepDurationFor(request);
    const Tests stepOnly{true, false, false};
    const Tests theRest{false, true, true, true, false};

    // 0. The gains in use, on every test the search scores: the bar tuned gains must clear.
    Candidate current;
    current.gains = request.current;
    current.inUse = true;
    current.designed = false;
    {
        std::vector<Candidate> inUse{current};
        search.run(inUse, {true, true, true, true, false}, 0.0, 0.04);
        current = inUse.front();
    }

    // 1. The grid, the planned step only.
    std::vector<Candidate> grid;
    for (double factor : kDampingFactors) {
        for (int k = 0; k < kSettlingSteps; ++k)
            grid.push_back(
                search.candidate(zeta0 * factor, kFastestDesignS * std::pow(gridRatio(), k)));
    }
    search.run(grid, stepOnly, 0.04, 0.35);
    auto usableOf = [&](const std::vector<Candidate>& all) {
        std::vector<Candidate> usable;
        std::copy_if(all.begin(), all.end(), std::back_inserter(usable),
                     [&](const Candidate& c) { return search.stepOk(c); });
        return usable;
    };
    std::vector<Candidate> usable = usableOf(grid);
    if (usable.empty()) {
        // A slow camera: the grid again with the estimator's bias drifting faster, and every
        // design given twice as long in case the rig only settles slowly.
        search.stepDurationS *= 2.0;
        for (auto& c : grid) {
            c.gains.estimator.accelerationNoiseMps2 = kFastDriftNoise;
            c.gains.estimator.biasDriftMps2PerRootS = kFastDrift;
            c.performance = {};
        }
        search.run(grid, stepOnly, 0.35, 0.4);
        usable = usableOf(grid);
    }
    for (std::size_t i = 0; i < std::size(kGentlerMoveTiltsDeg) && usable.empty(); ++i) {
        grid = withMoves(std::move(grid), degToRad(kGentlerMoveTiltsDeg[i]));
        const double share = 0.05 / std::size(kGentlerMoveTiltsDeg);
        search.run(grid, stepOnly, 0.4 + share * i, 0.4 + share * (i + 1));
        usable = usableOf(grid);
    }
    if (usable.empty()) {
        search.keepMargin = false;
        usable = usableOf(grid);
    }
    if (search.stepOk(current))
        usable.push_back(current);  // the gains in use are a design like any other
    if (usable.empty()) {
        std::ostringstream why;
        why.precision(3);
        why << "no design the search tried, nor the gains in use, settles a 10 cm planned step on "
               "this twin within "
            << search.stepDurationS << " s with at most " << request.overshootPct << " % overshoot";
        const Candidate* quickest = nullptr;
        for (const auto& c : grid) {
            if (!c.performance.fell && c.performance.stepSettlingS &&
                (!quickest || *c.performance.stepSettlingS < *quickest->performance.stepSettlingS))
                quickest = &c;
        }
        if (quickest) {
            why << "; the fastest design found settles in " << *quickest->performance.stepSettlingS
                << " s with " << quickest->performance.stepOvershootPct.value_or(0.0)
                << " % overshoot";
            result.chosen = *quickest;
            result.predicted = quickest->performance;
        }
        result.refusal = why.str();
        result.currentMeasured = measureOverSeeds(rig, twin, request.current, kCheckSeeds,
                                                  Tests::all(), search.stepDurationS);
        result.twinRuns = search.twinRuns + 6 * static_cast<int>(kCheckSeeds.size());
        return result;
    }
    auto byStep = [&](const Candidate& a, const Candidate& b) {
        const double missA = search.stepMiss(a), missB = search.stepMiss(b);
        if (missA != missB)
            return missA < missB;
        return search.stepOffAsked(a) < search.stepOffAsked(b);
    };
    std::sort(usable.begin(), usable.end(), byStep);

    // 2. Finer in settling time and damping round the best designed one (the grid is coarse).
    const auto bestDesigned =
        std::find_if(usable.begin(), usable.end(), [&](const Candidate& c) { return !c.inUse; });
    if (bestDesigned != usable.end()) {
        const SecondOrderDesign best = bestDesigned->design;
        std::vector<Candidate> refined;
        for (double dz : {0.92, 1.0, 1.08}) {
            for (int k = 0; k < kRefineSteps; ++k) {
                const double f = std::pow(gridRatio(), -1.0 + 2.0 * (k + 0.5) / kRefineSteps);
                Candidate c = search.candidate(best.dampingRatio * dz, best.settlingS() * f);
                // The pass it came from: its estimator and its moves.
                c.gains.estimator = bestDesigned->gains.estimator;
                c.gains.moveTiltPerLoopDelayRad = bestDesigned->gains.moveTiltPerLoopDelayRad;
                refined.push_back(c);
            }
        }
        search.run(refined, stepOnly, 0.45, 0.5);
        for (auto& c : usableOf(refined))
            usable.push_back(c);
        std::sort(usable.begin(), usable.end(), byStep);
    }

    // 3. The shortlist on the plain step, push and hold too.
    const double bestMiss = search.stepMiss(usable.front());
    std::vector<Candidate> shortlist;
    for (const auto& c : usable) {
        if (!c.inUse && search.closeToBest(c, bestMiss) && shortlist.size() < kShortlistSize)
            shortlist.push_back(c);
    }
    search.run(shortlist, theRest, 0.5, 0.62);

    // 4. The estimator retuned for the best few of the shortlist.
    // The gains in use on the check's fresh noise, every test. Asked for the fastest, tuned
    // gains must step no slower than these, when these keep the ball and the overshoot asked:
    // gains that are quicker only by overshooting more set no bar.
    result.currentMeasured = measureOverSeeds(rig, twin, request.current, kCheckSeeds, Tests::all(),
                                              search.stepDurationS);
    search.twinRuns += 6 * static_cast<int>(kCheckSeeds.size());
    // The planned step in the overshoot asked, and the plain step settled too: gains whose
    // plain step never settles on some seed serve no one who turns planning off.
    auto meetsRequest = [&](const Performance& p) {
        return !p.fell && p.stepSettlingS && p.plainStepSettlingS &&
               p.stepOvershootPct.value_or(0.0) <= request.overshootPct;
    };
    const bool currentMeets = meetsRequest(result.currentMeasured);
    const bool holdToCurrent = fastest && currentMeets;
    std::vector<Candidate> best = ranked(shortlist, current, holdToCurrent);
    std::vector<Candidate> retuned;
    for (std::size_t i = 0; i < std::min(kRetuned, best.size()); ++i) {
        for (double noise : kAccelerationNoises) {
            for (double drift : kBiasDrifts) {
                Candidate c = best[i];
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
    search.run(retuned, {true, true, true, true, false}, 0.62, 0.85);
    for (const auto& c : retuned) {
        if (search.closeToBest(c, bestMiss))
            shortlist.push_back(c);
    }

    // 5. When every design on the shortlist drops the ball somewhere (stiff gains on slow
    // servos with play lose it to a push), softer ones get their chance, with gentler moves too
    // (soft gains overshoot more): spread over all of them, nearest the request first. Else,
    // asked for the fastest, when nothing beats the gains in use everywhere (a twin they
    // already hold well), the slower designs that still step sooner than they do get theirs.
    // (A settling time asked keeps the designs near it.)
    const bool noneComplete = std::none_of(shortlist.begin(), shortlist.end(), complete);
    if (noneComplete) {
        std::vector<Candidate> pool;
        for (const auto& c : usable) {
            if (!c.inUse && !search.closeToBest(c, bestMiss))
                pool.push_back(c);
        }
        const double gridTiltRad = grid.front().gains.moveTiltPerLoopDelayRad;
        for (double tiltDeg : kGentlerMoveTiltsDeg) {
            if (degToRad(tiltDeg) >= gridTiltRad)
                continue;
            std::vector<Candidate> gentle = withMoves(grid, degToRad(tiltDeg));
            search.run(gentle, stepOnly, 0.85, 0.86);
            for (auto& c : usableOf(gentle))
                pool.push_back(c);
        }
        std::sort(pool.begin(), pool.end(), byStep);
        std::vector<Candidate> softer;
        const std::size_t stride = std::max<std::size_t>(1, pool.size() / kShortlistSize);
        for (std::size_t i = 0; i < pool.size() && softer.size() < kShortlistSize; i += stride)
            softer.push_back(pool[i]);
        search.run(softer, theRest, 0.86, 0.88);
        shortlist.insert(shortlist.end(), softer.begin(), softer.end());
    } else if (fastest && !anyBeats(shortlist, current) && current.performance.stepSettlingS) {
        std::vector<Candidate> slower;
        for (const auto& c : usable) {
            if (!c.inUse && !search.closeToBest(c, bestMiss) &&
                *c.performance.stepSettlingS <= *current.performance.stepSettlingS &&
                slower.size() < kShortlistSize)
                slower.push_back(c);
        }
        search.run(slower, theRest, 0.85, 0.88);
        shortlist.insert(shortlist.end(), slower.begin(), slower.end());
    }
    if (complete(current) && search.closeToBest(current, bestMiss))
        shortlist.push_back(current);  // the gains in use compete, when they meet the request
    best = ranked(shortlist, current, holdToCurrent);

    // 6. The best few on noise the search never saw, every test including the circle and the
    // sequence: the first that keeps the ball and the overshoot asked (and, asked for the
    // fastest, is no slower than the gains in use there) is the answer; else the gains in use,
    // if they do; else nothing is met, and the closest one tried is named.
    result.twinRuns = search.twinRuns;
    const Candidate* chosen = nullptr;
    const Candidate* closest = nullptr;
    Performance closestMeasured;
    for (std::size_t i = 0; i < std::min(kValidated, best.size()) && !chosen; ++i) {
        const Performance measured = measureOverSeeds(rig, twin, best[i].gains, kCheckSeeds,
                                                      Tests::all(), search.stepDurationS);
        result.twinRuns += 6 * static_cast<int>(kCheckSeeds.size());
        if (progress && !progress(0.88 + 0.1 * (i + 1) / kValidated))
            throw TuneCancelled();
        if (meetsRequest(measured) &&
            (!holdToCurrent ||
             noSlowerThan(measured, result.currentMeasured, kCheckedNoSlowerShare))) {
            chosen = &best[i];
            result.measured = measured;
        } else if (!measured.fell && measured.stepSettlingS && !closest) {
            closest = &best[i];
            closestMeasured = measured;
        }
    }
    // None kept the overshoot on fresh noise, nor do the gains in use: the same designs, and
    // then the gains in use, with gentler moves, since on a slow camera with play the move's
    // turn decides the overshoot.
    std::vector<Candidate> gentler;
    if (!chosen && !currentMeets) {
        std::vector<const Candidate*> again;
        for (std::size_t i = 0; i < std::min(kValidated, best.size()); ++i)
            again.push_back(&best[i]);
        again.push_back(&current);
        for (const Candidate* c : again) {
            for (double tiltDeg : kGentlerMoveTiltsDeg) {
                if (degToRad(tiltDeg) >= c->gains.moveTiltPerLoopDelayRad)
                    continue;
                Candidate gentle = *c;
                gentle.gains.moveTiltPerLoopDelayRad = degToRad(tiltDeg);
                gentle.inUse = false;  // no longer the gains in use
                gentler.push_back(gentle);
            }
        }
    }
    for (std::size_t i = 0; i < gentler.size() && !chosen; ++i) {
        const Performance measured = measureOverSeeds(rig, twin, gentler[i].gains, kCheckSeeds,
                                                      Tests::all(), search.stepDurationS);
        result.twinRuns += 6 * static_cast<int>(kCheckSeeds.size());
        if (progress && !progress(0.98))
            throw TuneCancelled();
        if (meetsRequest(measured)) {
            chosen = &gentler[i];
            result.measured = measured;
        }
    }
    if (!chosen && currentMeets) {
        chosen = &current;  // nothing the search found does better here than what is in use
        result.measured = result.currentMeasured;
    }
    bool met = chosen != nullptr;
    if (!chosen && closest) {
        chosen = closest;
        result.measured = closestMeasured;
    }
    if (!chosen) {
        chosen = best.empty() ? &usable.front() : &best.front();
        result.measured = measureOverSeeds(rig, twin, chosen->gains, kCheckSeeds, Tests::all(),
                                           search.stepDurationS);
    }
    result.chosen = *chosen;
    result.predicted = chosen->performance;
    const Performance& q = result.currentMeasured;
    if (!noWorse(result.measured.stepSettlingS, q.stepSettlingS))
        result.notBetterOn.push_back("step");
    if (!noWorse(result.measured.plainStepSettlingS, q.plainStepSettlingS))
        result.notBetterOn.push_back("plain step");
    if (!noWorse(result.measured.pushSettlingS, q.pushSettlingS))
        result.notBetterOn.push_back("push");
    if (!noWorse(result.measured.holdRmsMm, q.holdRmsMm))
        result.notBetterOn.push_back("hold");
    if (progress && !progress(1.0))
        throw TuneCancelled();

    std::ostringstream why;
    why.precision(3);
    if (!met) {
        why << "no design the search tried, nor the gains in use, keeps the ball on the plate "
               "through the step, push, hold, circle and sequence with at most "
            << request.overshootPct << " % overshoot on fresh noise";
        if (!result.measured.fell && result.measured.stepSettlingS)
            why << "; the closest settles in " << *result.measured.stepSettlingS << " s with "
                << result.measured.stepOvershootPct.value_or(0.0) << " % overshoot";
        result.refusal = why.str();
        return result;
    }
    const double reached = *result.measured.stepSettlingS;
    if (request.settlingS && reached > (1.0 + kSettlingTolerance) * *request.settlingS) {
        why << "this rig cannot settle a 10 cm step in " << *request.settlingS << " s with at most "
            << request.overshootPct << " % overshoot: the fastest the twin reached is " << reached
            << " s with " << result.measured.stepOvershootPct.value_or(0.0) << " % overshoot";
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
