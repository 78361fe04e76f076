#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "ballplate/tuning/gain_tuner.hpp"
#include "ballplate/tuning/second_order_design.hpp"

// Internal to the tuner: running designs on the twin and judging their planned step.
namespace ballplate::tuning {

// The search judges each design on three noise seeds; the best few are then checked on twelve
// others, and so are the gains in use, for the comparison the operator sees: with a rig's play,
// a stiff design's step grazes the 5 mm band on one seed in six or so, which six seeds miss.
inline const std::vector<std::uint64_t> kDesignSeeds = {1, 2, 3};
inline const std::vector<std::uint64_t> kCheckSeeds = {7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18};

// The shortlist: designs whose step is within this of the best (off the asked time, or slower
// than the fastest), judged on all three tests.
inline constexpr double kShortlistShare = 0.05;
inline constexpr double kFastestShortlistShare = 0.15;

/// `lot` again with moves turning `tiltRad` per loop delay, to be measured afresh.
std::vector<Candidate> withMoves(std::vector<Candidate> lot, double tiltRad);

/// What one search keeps: the request, the model and the counters.
class DesignSearch {
  public:
    DesignSearch(const config::RigConfig& rig, const twin::TwinParams& twin,
                 const TuneRequest& request, const TuneProgress& progress)
        : rig_(rig), twin_(twin), request_(request), progress_(progress) {}

    double stepDurationS = 0.0;
    int twinRuns = 0;
    /// Hold a point of overshoot in hand (see stepOk); dropped when no design meets it, and the
    /// check on fresh noise then holds the overshoot to the request itself.
    bool keepMargin = true;

    Candidate candidate(double zeta, double settlingS) const {
        Candidate c;
        c.design = designForSettling(std::clamp(zeta, 0.3, 2.5), settlingS);
        c.gains = modelledGains(twin_, c.design);
        return c;
    }

    // Measures `tests` of every candidate on the design seeds, on all threads.
    void run(std::vector<Candidate>& candidates, const Tests& tests, double from, double to);

    // The search keeps a point of overshoot in hand: on noise it has not seen a design's
    // overshoot varies by about that much, and past 5 % a 10 cm step leaves the 5 mm band
    // again, which doubles its settling time.
    bool stepOk(const Candidate& c) const {
        const double limit = keepMargin ? overshootInHandPct() : request_.overshootPct;
        return !c.performance.fell && c.performance.stepSettlingS &&
               c.performance.stepOvershootPct.value_or(0.0) <= limit;
    }
    // The overshoot asked, less the point held in hand.
    double overshootInHandPct() const {
        return std::max(0.5 * request_.overshootPct, request_.overshootPct - 1.0);
    }
    // How far a step is from the request: later than the asked time (a share; 0 when it settles
    // in time), or its settling time. A planned step's time is mostly the plan's, so a request
    // is a bound, not a target: any design settling within it will do.
    double stepMiss(const Candidate& c) const {
        const double s = *c.performance.stepSettlingS;
        return request_.settlingS ? std::max(0.0, s - *request_.settlingS) / *request_.settlingS
                                  : s;
    }
    // Among designs that miss equally (all in time), the quicker first: the shortlist then holds
    // the stiffer designs that recover from a push sooner, not only the softest that still
    // make the time.
    double stepOffAsked(const Candidate& c) const { return *c.performance.stepSettlingS; }
    bool closeToBest(const Candidate& c, double bestMiss) const {
        return stepOk(c) &&
               stepMiss(c) <= (request_.settlingS ? bestMiss + kShortlistShare
                                                  : bestMiss * (1.0 + kFastestShortlistShare));
    }

  private:
    void merge(Candidate& c, const Tests& tests) const;

    const config::RigConfig& rig_;
    const twin::TwinParams& twin_;
    const TuneRequest& request_;
    const TuneProgress& progress_;
};

}  // namespace ballplate::tuning
