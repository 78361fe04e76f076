#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/tuning/gain_tuner.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::tuning {

/// How the tuner and the default gains did on one drawn rig, judged on noise neither the
/// search nor its own check saw.
struct RigVerdict {
    TuneResult fastest;               ///< `tune` asked for the fastest
    std::optional<TuneResult> asked;  ///< `tune` asked for a settling time it can reach
    double askedSettlingS = 0.0;      ///< the time asked: 1.25× the fastest tuned step
    Performance tuned;                ///< the fastest tuning's gains on the held-out seeds
    Performance defaults;             ///< the default gains on the same seeds
    double fastestTuneS = 0.0;        ///< wall-clock time the fastest tuning took

    bool served() const { return fastest.met; }
    /// The defaults' planned step typically (the median seed) overshoots no more than the 5 %
    /// tune asks. By the worst seed, the more seeds the fewer rigs would set a bar.
    bool defaultsMeetOvershoot() const;
    /// The defaults' plain step typically overshoots no more than the 5 % tune asks.
    bool defaultsPlainMeetsOvershoot() const;
    /// Either step typically (the median seed) slower than with the defaults by more than 5 %,
    /// where the defaults keep that step's overshoot within the request (a step quicker only by
    /// overshooting more sets no bar), or never settled where the defaults settle it. A worst seed
    /// is a poor judge here: a stiff design on a rig with play grazes the 5 mm band on one seed in
    /// ten, and the worst of a few seeds then reports 1.05 s for a step that takes 0.68 s nine
    /// times in ten.
    bool slowerThanDefaults() const;
    /// The same judged by the worst held-out seed (reported beside it).
    bool slowerOnItsWorstSeed() const;
    bool tunedDropped() const { return tuned.fell; }
    /// Served, no slower and nothing dropped: what the issue asks of every rig.
    bool tunerPasses() const;
    /// The defaults settle the planned step within the shipped step's 8 s (on every held-out
    /// seed) and drop the ball nowhere. A ball that wanders in and out of the 5 mm band for
    /// longer is not what an operator calls settled.
    bool defaultsPass() const;
};

/// The seeds the verdicts are judged on (the tuner designs on 1–3 and checks on 7–18): 101–106,
/// or the first `count` from 101 (the bench judges again on twelve).
std::vector<std::uint64_t> heldOutSeeds(std::size_t count = 6);

/// `gains` on `twin` of `rig`, every test, on `seeds`: the measure of a verdict.
Performance measureHeldOut(const config::RigConfig& rig, const twin::TwinParams& twin,
                           const control::ControllerGains& gains,
                           const std::vector<std::uint64_t>& seeds = heldOutSeeds());

/// Gains measured so settle the planned step within the shipped step's 8 s on every seed and
/// drop the ball nowhere (RigVerdict::defaultsPass).
bool survives(const Performance& measured);

/// Tunes `twin` of `rig` as fast as it goes (and, if `alsoAsked`, for 1.25× the time that
/// reached) and measures the tuned and the default gains on the held-out seeds, every test.
RigVerdict judgeTuning(const config::RigConfig& rig, const twin::TwinParams& twin, bool alsoAsked,
                       unsigned threads = 0);

}  // namespace ballplate::tuning
