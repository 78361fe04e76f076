#include "gain_search.hpp"

#include <optional>
#include <vector>

#include "ballplate/common/units.hpp"

// The changes to one candidate the check tries: gentler and bolder moves, and the gains in use
// changed a little.
namespace ballplate::tuning {
namespace {

// Bolder moves, tried last on the gains found (asked for the fastest): more of the tilt for the
// move at a faster turn. Sooner on a rig the twin knows as it is, but the wider move amplifies
// what the loop does not know of it, so the shipped moves stay half the tilt and only the check
// on the rig's own twin decides (docs/control.md: on the default twin the defaults' held step
// goes 0.59 -> 0.54 s at 65 % and 8 deg; across drawn rigs the same moves overshoot more).
struct BolderMove {
    double tiltShare;
    double tiltPerLoopDelayDeg;
};
constexpr BolderMove kBolderMoves[] = {{0.65, 8.0}, {0.75, 9.0}};
// Sooner means the median seed's clicked step at least this share sooner, no seed's later, and
// the started step no later on the median seed.
constexpr double kBolderSoonerShare = 0.03;

}  // namespace

std::optional<GainSearch::Measured> GainSearch::inUseVariantNoSlowerThan(const Performance& found) {
    for (const Candidate& g : inUseVariants()) {
        const Performance p = measured(g);
        reportProgress(0.98);
        if (meetsRequestNoSlowerThan(p, &found) && keepsPlainOfInUse(p))
            return Measured{g, p};
    }
    return std::nullopt;
}

std::optional<GainSearch::Measured> GainSearch::withBolderMoves(const Candidate& chosen,
                                                                const Performance& p) {
    if (chosen.gains.moveTiltShare != control::kMoveTiltShare ||
        chosen.gains.moveTiltPerLoopDelayRad != control::kMoveTiltPerLoopDelayRad)
        return std::nullopt;
    std::optional<Measured> boldest;
    const Performance* bar = &p;
    ClickedStep barClicked = clickedOnCheck(chosen);
    for (const BolderMove& move : kBolderMoves) {
        control::ControllerGains gains = chosen.gains;
        gains.moveTiltShare = move.tiltShare;
        gains.moveTiltPerLoopDelayRad = degToRad(move.tiltPerLoopDelayDeg);
        Measured bolder{changedTo(chosen, gains), {}};
        bolder.performance = measured(bolder.candidate);
        reportProgress(0.99);
        const Performance& q = bolder.performance;
        if (!meetsRequest(q) || !q.typicalStepSettlingS || !bar->typicalStepSettlingS ||
            *q.typicalStepSettlingS > *bar->typicalStepSettlingS)
            break;
        // Judged by the step an operator clicks, not the started one: the started step waits
        // for the camera's first frame and the estimator's first look at the plate, which no
        // move shortens.
        const ClickedStep clicked = clickedOnCheck(bolder.candidate);
        reportProgress(0.99);
        const bool sooner = !clicked.fell && clicked.overshootPct <= request_.overshootPct &&
                            clicked.typicalSettlingS && barClicked.typicalSettlingS &&
                            *clicked.typicalSettlingS <=
                                (1.0 - kBolderSoonerShare) * *barClicked.typicalSettlingS &&
                            *clicked.settlingS <= *barClicked.settlingS;
        if (!sooner)
            break;
        // Never searched, only checked: the check's figures are all there is to predict by.
        bolder.candidate.performance = q;
        boldest = std::move(bolder);
        bar = &boldest->performance;
        barClicked = clicked;
    }
    return boldest;
}

std::vector<Candidate> GainSearch::inUseVariants() const {
    if (!result_.currentMeasured.fell) {
        std::vector<Candidate> variants{changedTo(current_, withShorterPrediction(current_.gains))};
        for (const Candidate& g : gentlerMovesOf(current_))
            variants.push_back(g);
        return variants;
    }
    // Dropped: on servos slower than the commands turn, a push rings until the ball leaves
    // (docs/control.md); paced to the servos, the same gains turn only as the plate can.
    const Candidate paced = changedTo(current_, pacedForServos(current_.gains, twin_));
    if (paced.gains == current_.gains)
        return gentlerMovesOf(current_);
    std::vector<Candidate> variants{paced};
    for (const Candidate& g : gentlerMovesOf(paced))
        variants.push_back(g);
    return variants;
}

Candidate GainSearch::changedTo(const Candidate& c, const control::ControllerGains& gains) {
    Candidate changed = c;
    changed.gains = gains;
    changed.inUse = false;  // no longer the gains in use
    return changed;
}

std::vector<Candidate> GainSearch::gentlerMovesOf(const Candidate& c) const {
    std::vector<Candidate> gentler;
    for (double tiltDeg : kGentlerMoveTiltsDeg) {
        if (degToRad(tiltDeg) >= c.gains.moveTiltPerLoopDelayRad)
            continue;
        control::ControllerGains gains = c.gains;
        gains.moveTiltPerLoopDelayRad = degToRad(tiltDeg);
        gentler.push_back(changedTo(c, gains));
    }
    return gentler;
}

}  // namespace ballplate::tuning
