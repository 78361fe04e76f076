#pragma once

#include <vector>

#include "ballplate/tuning/gain_tuner.hpp"
#include "design_search.hpp"

// Internal to the tuner: the search for gains, pass by pass.
namespace ballplate::tuning {

/// One tune: the grid of designs on the planned step, refined round the best, the shortlist on
/// every test, its estimator retuned, then the best few checked on noise the search never saw.
class GainSearch {
  public:
    /// Throws std::invalid_argument for a request or twin that is not usable.
    GainSearch(const config::RigConfig& rig, const twin::TwinParams& twin,
               const TuneRequest& request, const TuneProgress& progress);

    /// Runs every pass; the result says whether the request was met, and if not, why.
    TuneResult run();

  private:
    void measureGainsInUse();
    void searchGrid();
    TuneResult refuseForNoStep();
    void refineRoundTheBest();
    void shortlistOnEveryTest();
    void retuneTheEstimator();
    void widenTheShortlist();
    TuneResult checkOnFreshNoise();
    TuneResult judged(const Candidate& chosen, bool met);

    std::vector<Candidate> usableOf(const std::vector<Candidate>& all) const;
    bool byStep(const Candidate& a, const Candidate& b) const;
    void sortByStep(std::vector<Candidate>& lot) const;
    bool meetsRequest(const Performance& p) const;
    /// The plain step settled within the overshoot asked, and nothing dropped.
    bool plainMeetsRequest(const Performance& p) const;
    /// `c` with each of the gentler moves the check tries, where they are gentler than its own.
    std::vector<Candidate> gentlerMovesOf(const Candidate& c) const;
    Performance measured(const Candidate& c);
    void reportProgress(double fraction) const;

    const config::RigConfig& rig_;
    const twin::TwinParams& twin_;
    const TuneRequest& request_;
    const TuneProgress& progress_;
    const bool fastest_;
    const double zeta0_;
    DesignSearch search_;
    TuneResult result_;
    Candidate current_;  // the gains in use
    std::vector<Candidate> grid_;
    std::vector<Candidate> usable_;  // designs whose planned step meets the request, best first
    std::vector<Candidate> shortlist_;
    std::vector<Candidate> best_;
    double bestMiss_ = 0.0;
    bool currentMeets_ = false;
    bool holdToCurrent_ = false;
};

}  // namespace ballplate::tuning
