#pragma once

#include <optional>
#include <vector>

#include "ballplate/tuning/clicked_step.hpp"
#include "ballplate/tuning/gain_tuner.hpp"
#include "design_search.hpp"

// Internal to the tuner: the search for gains, pass by pass.
namespace ballplate::tuning {

/// Gentler moves (the tilt's turn per loop delay, 6° by default), tried where nothing else meets
/// the request: on a slow camera with play the move's own turn, not the gains, decides the
/// overshoot.
inline constexpr double kGentlerMoveTiltsDeg[] = {4.0, 2.5, 1.5};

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

    /// A candidate with its figures on the check's seeds.
    struct Measured {
        Candidate candidate;
        Performance performance;
    };
    /// The first of inUseVariants() that meets the request and is no slower on either step than
    /// `found`, on the check's seeds.
    std::optional<Measured> inUseVariantNoSlowerThan(const Performance& found);
    /// `chosen` (measured as `p`) with the boldest of the bolder moves that, one after another,
    /// each meets the request and steps sooner than the one before it when clicked (and no later
    /// when started), on the check's seeds;
    /// nothing where the first does not, or `chosen`'s moves are not the default ones.
    std::optional<Measured> withBolderMoves(const Candidate& chosen, const Performance& p);

    /// Drops the designs whose gains the controller would refuse.
    static void dropUnusable(std::vector<Candidate>& lot);
    std::vector<Candidate> usableOf(const std::vector<Candidate>& all) const;
    bool byStep(const Candidate& a, const Candidate& b) const;
    void sortByStep(std::vector<Candidate>& lot) const;
    /// Kept the overshoot asked on every seed, settled both steps, dropped nothing, in time.
    bool meetsRequest(const Performance& p) const;
    /// As meetsRequest and, where a bar is given, no slower than it on either step by the
    /// check's rule (worst seed and median).
    bool meetsRequestNoSlowerThan(const Performance& p, const Performance* bar) const;
    /// As meetsRequest, whatever the time.
    bool keepsOvershoot(const Performance& p) const;
    /// The planned step's worst seed within the time asked (with its tolerance), if one is.
    bool inTime(const Performance& p) const;
    /// As meetsRequest, by the planned step's median seed's overshoot, held to `overshootPct`
    /// if given, else to the request's.
    bool typicallyMeetsRequest(const Performance& p,
                               std::optional<double> overshootPct = std::nullopt) const;
    /// Where the gains in use keep the ball, `p`'s plain step within 5 % of theirs (worst seed
    /// and median), as a change to them must keep it.
    bool keepsPlainOfInUse(const Performance& p) const;
    /// The plain step settled, its median seed within the overshoot asked, and nothing dropped.
    bool plainTypicallyMeetsRequest(const Performance& p) const;
    /// The gains in use, changed as little as the check asks: where they drop the ball, paced to
    /// the twin's servos, then so with gentler moves; else predicting a shorter delay, then with
    /// gentler moves.
    std::vector<Candidate> inUseVariants() const;
    /// `c` with `gains` instead of its own, no longer the gains in use.
    static Candidate changedTo(const Candidate& c, const control::ControllerGains& gains);
    /// `c` with each of the gentler moves the check tries, where they are gentler than its own.
    std::vector<Candidate> gentlerMovesOf(const Candidate& c) const;
    Performance measured(const Candidate& c);
    /// `c`'s clicked step on the check's seeds, a quarter frame's phase apart.
    ClickedStep clickedOnCheck(const Candidate& c);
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
