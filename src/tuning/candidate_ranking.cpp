#include "candidate_ranking.hpp"

#include <algorithm>

namespace ballplate::tuning {
namespace {

// A design holds better than the gains in use when its hold RMS is under this share of theirs.
constexpr double kHoldMargin = 0.95;

// Push settling and hold RMS together, each against the best of the lot: lower is better. The
// step is not scored: the shortlist holds only designs whose step is near the best (or near
// the time asked), and a planned step's time is mostly the plan's.
class Scorer {
  public:
    explicit Scorer(const std::vector<Candidate>& lot) {
        for (const auto& c : lot) {
            if (!complete(c))
                continue;
            push_ = std::min(push_, *c.performance.pushSettlingS);
            hold_ = std::min(hold_, *c.performance.holdRmsMm);
        }
    }
    double operator()(const Candidate& c) const {
        if (!complete(c))
            return 1e18;
        return *c.performance.pushSettlingS / std::max(push_, 1e-3) +
               *c.performance.holdRmsMm / std::max(hold_, 1e-6);
    }

  private:
    double push_ = 1e9, hold_ = 1e9;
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

}  // namespace

bool noWorse(const std::optional<double>& mine, const std::optional<double>& theirs) {
    return mine && (!theirs || *mine <= *theirs);
}

bool complete(const Candidate& c) {
    return !c.performance.fell && c.performance.stepSettlingS && c.performance.plainStepSettlingS &&
           c.performance.pushSettlingS && c.performance.holdRmsMm;
}

namespace {

bool within(const std::optional<double>& mine, const std::optional<double>& theirs, double share) {
    return !theirs || (mine && *mine <= (1.0 + share) * *theirs);
}

}  // namespace

bool plainNoSlowerThan(const Performance& p, const Performance& q, double share) {
    return within(p.plainStepSettlingS, q.plainStepSettlingS, share) &&
           within(p.typicalPlainStepSettlingS, q.typicalPlainStepSettlingS, share);
}

bool noSlowerThan(const Performance& p, const Performance& q, double share) {
    return within(p.stepSettlingS, q.stepSettlingS, share) &&
           within(p.typicalStepSettlingS, q.typicalStepSettlingS, share) &&
           plainNoSlowerThan(p, q, share);
}

bool anyBeats(const std::vector<Candidate>& candidates, const Candidate& current) {
    return std::any_of(candidates.begin(), candidates.end(),
                       [&](const auto& c) { return complete(c) && beats(c, current); });
}

std::vector<Candidate> ranked(const std::vector<Candidate>& candidates, const Candidate& current,
                              bool noSlower) {
    const Scorer score(candidates);
    std::vector<Candidate> out;
    for (const auto& c : candidates) {
        if (complete(c) && (!noSlower || noSlowerThan(c.performance, current.performance)))
            out.push_back(c);
    }
    std::stable_sort(out.begin(), out.end(), [&](const Candidate& a, const Candidate& b) {
        const bool aBeats = beats(a, current), bBeats = beats(b, current);
        if (aBeats != bBeats)
            return aBeats;
        return score(a) < score(b);
    });
    return out;
}

}  // namespace ballplate::tuning
