#include "gain_search.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>

#include "ballplate/common/units.hpp"
#include "candidate_ranking.hpp"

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
// A change to the gains in use (inUseVariants) keeps their plain step within the 5 %,
// where they keep the ball: a shorter prediction can slow it (seed 2033's #6: 1.51 against
// 1.25 s), and their plain step is what anyone who turns planning off keeps.
constexpr double kVariantPlainShare = 0.05;
// A request is met when the twin's step settles within this share of the asked time.
constexpr double kSettlingTolerance = 0.20;
// How many of the best designs are checked on fresh noise, in order, before the gains in use.
constexpr std::size_t kValidated = 4;

const Tests kStepOnly{true, false, false};
const Tests kTheRest{false, true, true, true, false};
const Tests kEverySearchTest{true, true, true, true, false};

// Long enough to see a slow request settle, and whether a fast one stays settled.
double stepDurationFor(const TuneRequest& request) {
    return std::max(8.0, 2.0 * request.settlingS.value_or(0.0) + 2.0);
}

double gridRatio() {
    return std::pow(kSlowestDesignS / kFastestDesignS, 1.0 / (kSettlingSteps - 1));
}

double validatedDampingRatio(const TuneRequest& request, const twin::TwinParams& twin) {
    if (auto problem = request.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    if (auto problem = twin.validate(); !problem.empty())
        throw std::invalid_argument("twin: " + problem);
    return dampingRatioForOvershoot(request.overshootPct);
}

// Whether `gentler` (the gains in use with gentler moves, so with their plain step) loses less
// of the planned step's speed against `slowerPlain` than `slowerPlain` loses of the plain step's
// against it, both on the median seed (as the plain step's bar is set), and leaves no seed's
// planned step later than the gains in use (`inUse`) leave it: a gentler move grazing the band
// for 15 s on one seed is no answer to a plain step 5 % slower.
bool losesLessThan(const Performance& gentler, const Performance& slowerPlain,
                   const Performance& inUse) {
    if (!gentler.typicalStepSettlingS || !slowerPlain.typicalStepSettlingS ||
        !gentler.typicalPlainStepSettlingS || !slowerPlain.typicalPlainStepSettlingS ||
        !gentler.stepSettlingS || !inUse.stepSettlingS)
        return false;
    const double plannedLost = *gentler.typicalStepSettlingS / *slowerPlain.typicalStepSettlingS;
    const double plainLost =
        *slowerPlain.typicalPlainStepSettlingS / *gentler.typicalPlainStepSettlingS;
    return plannedLost < plainLost && *gentler.stepSettlingS <= *inUse.stepSettlingS;
}

}  // namespace

GainSearch::GainSearch(const config::RigConfig& rig, const twin::TwinParams& twin,
                       const TuneRequest& request, const TuneProgress& progress)
    : rig_(rig),
      twin_(twin),
      request_(request),
      progress_(progress),
      fastest_(!request.settlingS),
      zeta0_(validatedDampingRatio(request, twin)),
      search_(rig, twin, request, progress) {}

TuneResult GainSearch::run() {
    result_.analytic = designForSettling(zeta0_, request_.settlingS.value_or(kFastestDesignS));
    search_.stepDurationS = stepDurationFor(request_);
    measureGainsInUse();
    searchGrid();
    if (usable_.empty())
        return refuseForNoStep();
    sortByStep(usable_);
    refineRoundTheBest();
    shortlistOnEveryTest();
    retuneTheEstimator();
    widenTheShortlist();
    return checkOnFreshNoise();
}

// The gains in use, on every test the search scores: the bar tuned gains must clear.
void GainSearch::measureGainsInUse() {
    current_.gains = request_.current;
    current_.inUse = true;
    current_.designed = false;
    std::vector<Candidate> inUse{current_};
    search_.run(inUse, kEverySearchTest, 0.0, 0.04);
    current_ = inUse.front();
}

// The grid, the planned step only; when no design meets the request, again with a faster
// drifting estimator, then with gentler moves, then without the overshoot's margin.
void GainSearch::searchGrid() {
    for (double factor : kDampingFactors) {
        for (int k = 0; k < kSettlingSteps; ++k)
            grid_.push_back(
                search_.candidate(zeta0_ * factor, kFastestDesignS * std::pow(gridRatio(), k)));
    }
    dropUnusable(grid_);
    search_.run(grid_, kStepOnly, 0.04, 0.35);
    usable_ = usableOf(grid_);
    if (usable_.empty()) {
        // A slow camera: the bias drifting faster, and every design given twice as long in
        // case the rig only settles slowly.
        search_.stepDurationS *= 2.0;
        for (auto& c : grid_) {
            c.gains.estimator.accelerationNoiseMps2 = kFastDriftNoise;
            c.gains.estimator.biasDriftMps2PerRootS = kFastDrift;
            c.performance = {};
        }
        search_.run(grid_, kStepOnly, 0.35, 0.4);
        usable_ = usableOf(grid_);
    }
    for (std::size_t i = 0; i < std::size(kGentlerMoveTiltsDeg) && usable_.empty(); ++i) {
        grid_ = withMoves(std::move(grid_), degToRad(kGentlerMoveTiltsDeg[i]));
        const double share = 0.05 / std::size(kGentlerMoveTiltsDeg);
        search_.run(grid_, kStepOnly, 0.4 + share * i, 0.4 + share * (i + 1));
        usable_ = usableOf(grid_);
    }
    if (usable_.empty()) {
        search_.keepMargin = false;
        usable_ = usableOf(grid_);
    }
    if (search_.stepOk(current_))
        usable_.push_back(current_);  // the gains in use are a design like any other
}

TuneResult GainSearch::refuseForNoStep() {
    std::ostringstream why;
    why.precision(3);
    why << "no design the search tried, nor the gains in use, settles a 10 cm planned step on "
           "this twin within "
        << search_.stepDurationS << " s with at most " << request_.overshootPct << " % overshoot";
    const Candidate* quickest = nullptr;
    for (const auto& c : grid_) {
        if (!c.performance.fell && c.performance.stepSettlingS &&
            (!quickest || *c.performance.stepSettlingS < *quickest->performance.stepSettlingS))
            quickest = &c;
    }
    if (quickest) {
        why << "; the fastest design found settles in " << *quickest->performance.stepSettlingS
            << " s with " << quickest->performance.stepOvershootPct.value_or(0.0) << " % overshoot";
        result_.chosen = *quickest;
        result_.predicted = quickest->performance;
    }
    result_.refusal = why.str();
    result_.currentMeasured = measured(current_);
    result_.twinRuns = search_.twinRuns;
    return result_;
}

// Finer in settling time and damping round the best designed one (the grid is coarse).
void GainSearch::refineRoundTheBest() {
    const auto bestDesigned =
        std::find_if(usable_.begin(), usable_.end(), [](const Candidate& c) { return !c.inUse; });
    if (bestDesigned == usable_.end())
        return;
    const SecondOrderDesign best = bestDesigned->design;
    std::vector<Candidate> refined;
    for (double dz : {0.92, 1.0, 1.08}) {
        for (int k = 0; k < kRefineSteps; ++k) {
            const double f = std::pow(gridRatio(), -1.0 + 2.0 * (k + 0.5) / kRefineSteps);
            Candidate c = search_.candidate(best.dampingRatio * dz, best.settlingS() * f);
            // The pass it came from: its estimator and its moves.
            c.gains.estimator = bestDesigned->gains.estimator;
            c.gains.moveTiltPerLoopDelayRad = bestDesigned->gains.moveTiltPerLoopDelayRad;
            refined.push_back(c);
        }
    }
    dropUnusable(refined);
    search_.run(refined, kStepOnly, 0.45, 0.5);
    for (auto& c : usableOf(refined))
        usable_.push_back(c);
    sortByStep(usable_);
}

// The designs nearest the best step, on the plain step, push and hold too.
void GainSearch::shortlistOnEveryTest() {
    bestMiss_ = search_.stepMiss(usable_.front());
    for (const auto& c : usable_) {
        if (!c.inUse && search_.closeToBest(c, bestMiss_) && shortlist_.size() < kShortlistSize)
            shortlist_.push_back(c);
    }
    search_.run(shortlist_, kTheRest, 0.5, 0.62);
}

// The estimator retuned for the best few of the shortlist.
void GainSearch::retuneTheEstimator() {
    // The gains in use on the check's fresh noise, every test. Asked for the fastest, tuned
    // gains must step no slower than these, when these keep the ball and the overshoot asked:
    // gains that are quicker only by overshooting more set no bar.
    result_.currentMeasured = measured(current_);
    currentMeets_ = meetsRequest(result_.currentMeasured);
    holdToCurrent_ = fastest_ && typicallyMeetsRequest(result_.currentMeasured);
    best_ = ranked(shortlist_, current_, holdToCurrent_);
    std::vector<Candidate> retuned;
    for (std::size_t i = 0; i < std::min(kRetuned, best_.size()); ++i) {
        for (double noise : kAccelerationNoises) {
            for (double drift : kBiasDrifts) {
                Candidate c = best_[i];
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
    search_.run(retuned, kEverySearchTest, 0.62, 0.85);
    for (const auto& c : retuned) {
        if (search_.closeToBest(c, bestMiss_))
            shortlist_.push_back(c);
    }
}

// When every design on the shortlist drops the ball somewhere (stiff gains on slow servos with
// play lose it to a push), softer ones get their chance, with gentler moves too (soft gains
// overshoot more): spread over all of them, nearest the request first. Else, asked for the
// fastest, when nothing beats the gains in use everywhere (a twin they already hold well), the
// slower designs that still step sooner than they do get theirs. (A settling time asked keeps
// the designs near it.)
void GainSearch::widenTheShortlist() {
    const bool noneComplete = std::none_of(shortlist_.begin(), shortlist_.end(), complete);
    if (noneComplete) {
        std::vector<Candidate> pool;
        for (const auto& c : usable_) {
            if (!c.inUse && !search_.closeToBest(c, bestMiss_))
                pool.push_back(c);
        }
        const double gridTiltRad = grid_.front().gains.moveTiltPerLoopDelayRad;
        for (double tiltDeg : kGentlerMoveTiltsDeg) {
            if (degToRad(tiltDeg) >= gridTiltRad)
                continue;
            std::vector<Candidate> gentle = withMoves(grid_, degToRad(tiltDeg));
            search_.run(gentle, kStepOnly, 0.85, 0.86);
            for (auto& c : usableOf(gentle))
                pool.push_back(c);
        }
        sortByStep(pool);
        std::vector<Candidate> softer;
        const std::size_t stride = std::max<std::size_t>(1, pool.size() / kShortlistSize);
        for (std::size_t i = 0; i < pool.size() && softer.size() < kShortlistSize; i += stride)
            softer.push_back(pool[i]);
        search_.run(softer, kTheRest, 0.86, 0.88);
        shortlist_.insert(shortlist_.end(), softer.begin(), softer.end());
    } else if (fastest_ && !anyBeats(shortlist_, current_) && current_.performance.stepSettlingS) {
        std::vector<Candidate> slower;
        for (const auto& c : usable_) {
            if (!c.inUse && !search_.closeToBest(c, bestMiss_) &&
                *c.performance.stepSettlingS <= *current_.performance.stepSettlingS &&
                slower.size() < kShortlistSize)
                slower.push_back(c);
        }
        search_.run(slower, kTheRest, 0.85, 0.88);
        shortlist_.insert(shortlist_.end(), slower.begin(), slower.end());
    }
    if (complete(current_) && search_.closeToBest(current_, bestMiss_))
        shortlist_.push_back(current_);  // the gains in use compete, when they meet the request
    best_ = ranked(shortlist_, current_, holdToCurrent_);
}

// The best few on noise the search never saw, every test including the circle and the
// sequence: the first that keeps the ball and the overshoot asked (and, asked for the fastest,
// is no slower than the gains in use there) is the answer; one that misses the overshoot is
// followed by itself with gentler moves; then the gains in use changed as little as the check
// asks (inUseVariants); then the gains in use, if they do; else nothing is met, and the closest
// one tried is named.
TuneResult GainSearch::checkOnFreshNoise() {
    // Asked for the fastest, a plain step the gains in use settle within the overshoot asked is
    // a bar of its own, even where their planned step overshoots past it: gains whose planned
    // step is quicker only by overshooting less are no reason to lose the plain step's speed.
    // Those whose plain step on the search's seeds is no slower go first; the first that meets
    // the request regardless is the answer only when none of them does.
    const bool plainBar =
        fastest_ && !holdToCurrent_ && plainTypicallyMeetsRequest(result_.currentMeasured);
    std::vector<const Candidate*> best;
    for (const Candidate& c : best_)
        best.push_back(&c);
    if (plainBar)
        std::stable_partition(best.begin(), best.end(), [&](const Candidate* c) {
            return plainNoSlowerThan(c->performance, current_.performance);
        });
    best.resize(std::min(kValidated, best.size()));
    // Where the gains in use miss the request too, a design that overshoots on this noise gets
    // its chance with gentler moves (on a slow camera with play the move's turn decides the
    // overshoot; the plain step is the design's own, so one slower there is not retried).
    std::deque<Candidate> gentler;
    std::vector<const Candidate*> order = best;
    const Performance* inUseBar = holdToCurrent_ ? &result_.currentMeasured : nullptr;
    const Candidate* chosen = nullptr;
    const Candidate* closest = nullptr;
    const Candidate* slowerPlain = nullptr;
    const Candidate* late = nullptr;  // the quickest that keeps the overshoot, though not in time
    Performance closestMeasured, slowerPlainMeasured, lateMeasured;
    const auto noteIfLate = [&](const Candidate* c, const Performance& p) {
        if (keepsOvershoot(p) && !inTime(p) &&
            (!late || *p.stepSettlingS < *lateMeasured.stepSettlingS)) {
            late = c;
            lateMeasured = p;
        }
    };
    for (std::size_t i = 0; i < order.size() && !chosen; ++i) {
        const Performance p = measured(*order[i]);
        reportProgress(i < best.size() ? 0.88 + 0.1 * (i + 1) / kValidated : 0.98);
        noteIfLate(order[i], p);
        if (meetsRequestNoSlowerThan(p, inUseBar)) {
            if (!plainBar || plainNoSlowerThan(p, result_.currentMeasured, kCheckedNoSlowerShare)) {
                chosen = order[i];
                result_.measured = p;
            } else if (!slowerPlain) {
                slowerPlain = order[i];
                slowerPlainMeasured = p;
            }
            continue;
        }
        if (!p.fell && p.stepSettlingS && !closest) {
            closest = order[i];
            closestMeasured = p;
        }
        if (i < best.size() && !currentMeets_ && !keepsOvershoot(p)) {
            for (const Candidate& g : gentlerMovesOf(*order[i]))
                order.push_back(&gentler.emplace_back(g));
        }
    }
    // Where the gains in use miss the request, they changed a little (inUseVariants: a shorter
    // prediction or gentler moves, or where they drop the ball, paced to the servos) may meet it
    // and be no slower on either step than the design found: then they serve, the smaller change
    // (a soft design can win the ranking on push and hold and lose both steps).
    std::optional<Measured> rival;
    if (chosen && !chosen->inUse && fastest_ && !currentMeets_)
        rival = inUseVariantNoSlowerThan(result_.measured);
    if (rival) {
        chosen = &rival->candidate;
        result_.measured = rival->performance;
    }
    // The gains in use with gentler moves keep their own plain step, and the move's turn may be
    // all that overshoots (a shorter prediction moves both steps, the plain one within 5 %:
    // keepsPlainOfInUse). Rather than lose the plain step's speed to `slowerPlain`, they serve
    // where they keep the overshoot asked as a new design must (on every seed) or, like the
    // gains in use, on the median seed with the search's point in hand, and lose a smaller share
    // of the planned step than that design loses of the plain step (losesLessThan). Else, where
    // the gains in use miss the request, they (or, where those drop the ball, the gains paced to
    // the servos) serve as any design does.
    std::vector<Candidate> variants;
    if (!chosen && (slowerPlain || !currentMeets_))
        variants = inUseVariants();
    for (std::size_t i = 0; i < variants.size() && !chosen; ++i) {
        const Performance p = measured(variants[i]);
        reportProgress(0.98);
        noteIfLate(&variants[i], p);
        const bool serves =
            keepsPlainOfInUse(p) &&
            (slowerPlain
                 ? (meetsRequest(p) || typicallyMeetsRequest(p, search_.overshootInHandPct())) &&
                       losesLessThan(p, slowerPlainMeasured, result_.currentMeasured)
                 : meetsRequestNoSlowerThan(p, inUseBar));
        if (serves) {
            chosen = &variants[i];
            result_.measured = p;
        }
    }
    if (!chosen && slowerPlain) {
        chosen = slowerPlain;
        result_.measured = slowerPlainMeasured;
    }
    // The gains in use serve where they typically keep the overshoot asked (on the median seed,
    // if not on every one) in the time asked: held to them, a design slower only to keep one seed
    // in twelve within the overshoot is no answer to "as fast as it goes".
    if (!chosen && typicallyMeetsRequest(result_.currentMeasured)) {
        chosen = &current_;  // nothing the search found does better here than what is in use
        result_.measured = result_.currentMeasured;
    }
    noteIfLate(&current_, result_.currentMeasured);
    if (!chosen && late) {  // refused by the time it takes (see judged)
        chosen = late;
        result_.measured = lateMeasured;
    }
    const bool met = chosen != nullptr;
    std::optional<Measured> bolder;
    if (met && fastest_)
        bolder = withBolderMoves(*chosen, result_.measured);
    if (bolder) {
        chosen = &bolder->candidate;
        result_.measured = bolder->performance;
    }
    if (!chosen && closest) {
        chosen = closest;
        result_.measured = closestMeasured;
    }
    if (!chosen) {
        chosen = best_.empty() ? &usable_.front() : &best_.front();
        result_.measured = measured(*chosen);
    }
    return judged(*chosen, met);
}

// The answer, beside the gains in use, and why a request is not met.
TuneResult GainSearch::judged(const Candidate& chosen, bool met) {
    result_.twinRuns = search_.twinRuns;
    result_.chosen = chosen;
    result_.predicted = chosen.performance;
    const Performance& q = result_.currentMeasured;
    if (!noWorse(result_.measured.stepSettlingS, q.stepSettlingS))
        result_.notBetterOn.push_back("step");
    if (!noWorse(result_.measured.plainStepSettlingS, q.plainStepSettlingS))
        result_.notBetterOn.push_back("plain step");
    if (!noWorse(result_.measured.pushSettlingS, q.pushSettlingS))
        result_.notBetterOn.push_back("push");
    if (!noWorse(result_.measured.holdRmsMm, q.holdRmsMm))
        result_.notBetterOn.push_back("hold");
    reportProgress(1.0);

    std::ostringstream why;
    why.precision(3);
    if (!met) {
        why << "no design the search tried, nor the gains in use, keeps the ball on the plate "
               "through the step, push, hold, circle and sequence with at most "
            << request_.overshootPct << " % overshoot on fresh noise";
        if (!result_.measured.fell && result_.measured.stepSettlingS)
            why << "; the closest settles in " << *result_.measured.stepSettlingS << " s with "
                << result_.measured.stepOvershootPct.value_or(0.0) << " % overshoot";
        result_.refusal = why.str();
        return result_;
    }
    if (!inTime(result_.measured)) {
        why << "this rig cannot settle a 10 cm step in " << *request_.settlingS
            << " s with at most " << request_.overshootPct
            << " % overshoot: the fastest the twin reached is " << *result_.measured.stepSettlingS
            << " s with " << result_.measured.stepOvershootPct.value_or(0.0) << " % overshoot";
        result_.refusal = why.str();
        return result_;
    }
    result_.met = true;
    return result_;
}

// A design that asks for more than any rig balances with (a fast design whose damping settles
// it at its first entry into the band: 3 % overshoot at 0.3 s asks Kp 64 deg/cm) is no design:
// the controller refuses such gains.
void GainSearch::dropUnusable(std::vector<Candidate>& lot) {
    std::erase_if(lot, [](const Candidate& c) { return !c.gains.validate().empty(); });
}

std::vector<Candidate> GainSearch::usableOf(const std::vector<Candidate>& all) const {
    std::vector<Candidate> usable;
    std::copy_if(all.begin(), all.end(), std::back_inserter(usable),
                 [&](const Candidate& c) { return search_.stepOk(c); });
    return usable;
}

bool GainSearch::byStep(const Candidate& a, const Candidate& b) const {
    const double missA = search_.stepMiss(a), missB = search_.stepMiss(b);
    if (missA != missB)
        return missA < missB;
    return search_.stepOffAsked(a) < search_.stepOffAsked(b);
}

void GainSearch::sortByStep(std::vector<Candidate>& lot) const {
    std::sort(lot.begin(), lot.end(),
              [this](const Candidate& a, const Candidate& b) { return byStep(a, b); });
}

// The planned step in the overshoot asked, and the plain step settled too: gains whose plain
// step never settles on some seed serve no one who turns planning off.
bool GainSearch::meetsRequest(const Performance& p) const {
    return keepsOvershoot(p) && inTime(p);
}

bool GainSearch::meetsRequestNoSlowerThan(const Performance& p, const Performance* bar) const {
    return meetsRequest(p) && (!bar || noSlowerThan(p, *bar, kCheckedNoSlowerShare));
}

bool GainSearch::keepsOvershoot(const Performance& p) const {
    return !p.fell && p.stepSettlingS && p.plainStepSettlingS &&
           p.stepOvershootPct.value_or(0.0) <= request_.overshootPct;
}

bool GainSearch::inTime(const Performance& p) const {
    return !request_.settlingS ||
           (p.stepSettlingS &&
            *p.stepSettlingS <= (1.0 + kSettlingTolerance) * *request_.settlingS);
}

bool GainSearch::typicallyMeetsRequest(const Performance& p,
                                       std::optional<double> overshootPct) const {
    return !p.fell && p.stepSettlingS && p.plainStepSettlingS && inTime(p) &&
           p.typicalStepOvershootPct.value_or(0.0) <= overshootPct.value_or(request_.overshootPct);
}

bool GainSearch::keepsPlainOfInUse(const Performance& p) const {
    return result_.currentMeasured.fell ||
           plainNoSlowerThan(p, result_.currentMeasured, kVariantPlainShare);
}

bool GainSearch::plainTypicallyMeetsRequest(const Performance& p) const {
    return !p.fell && p.plainStepSettlingS &&
           p.typicalPlainStepOvershootPct.value_or(0.0) <= request_.overshootPct;
}

// Every test on the check's seeds, which the search never saw.
Performance GainSearch::measured(const Candidate& c) {
    search_.twinRuns += 6 * static_cast<int>(kCheckSeeds.size());
    return measureOverSeeds(rig_, twin_, c.gains, kCheckSeeds, Tests::all(), search_.stepDurationS);
}

ClickedStep GainSearch::clickedOnCheck(const Candidate& c) {
    search_.twinRuns += static_cast<int>(kCheckSeeds.size());
    return measureClickedStep(rig_, twin_, c.gains, kCheckSeeds, 1, search_.stepDurationS);
}

void GainSearch::reportProgress(double fraction) const {
    if (progress_ && !progress_(fraction))
        throw TuneCancelled();
}

}  // namespace ballplate::tuning
