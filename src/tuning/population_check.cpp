#include "ballplate/tuning/population_check.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>

namespace ballplate::tuning {
namespace {

// The allowance: tuned gains may step up to 5 % slower than the defaults.
constexpr double kSlowerShare = 0.05;
// Asked for a time, the tuner is asked 1.25× what it reached as fast as it goes: a request
// that is in reach, so a refusal would be wrong.
constexpr double kAskedOverFastest = 1.25;
// What `tune` asks unless told: at most 5 % overshoot.
constexpr double kAskedOvershootPct = 5.0;
// The shipped step scenario's length: settling later than that is not settling.
constexpr double kSettledWithinS = 8.0;

bool slower(const std::optional<double>& tuned, const std::optional<double>& defaults) {
    return defaults && (!tuned || *tuned > (1.0 + kSlowerShare) * *defaults);
}

// A step the defaults settle that the tuned gains never do is slower, whatever the overshoot.
bool unsettled(const std::optional<double>& tuned, const std::optional<double>& defaults) {
    return defaults && !tuned;
}

}  // namespace

bool RigVerdict::defaultsMeetOvershoot() const {
    return defaults.typicalStepOvershootPct &&
           *defaults.typicalStepOvershootPct <= kAskedOvershootPct;
}

bool RigVerdict::defaultsPlainMeetsOvershoot() const {
    return defaults.typicalPlainStepOvershootPct &&
           *defaults.typicalPlainStepOvershootPct <= kAskedOvershootPct;
}

namespace {

using StepFigure = std::optional<double> Performance::*;

// Each step is held to the defaults' time where the defaults keep that step's overshoot within
// the request: a step quicker only by overshooting past it sets no bar. `planned` and `plain`
// pick which seed's settling times judge (the typical or the worst).
bool slowerOn(const RigVerdict& v, StepFigure planned, StepFigure plain) {
    const Performance& t = v.tuned;
    const Performance& d = v.defaults;
    if (unsettled(t.*planned, d.*planned) || unsettled(t.*plain, d.*plain))
        return true;
    return (v.defaultsMeetOvershoot() && slower(t.*planned, d.*planned)) ||
           (v.defaultsPlainMeetsOvershoot() && slower(t.*plain, d.*plain));
}

}  // namespace

bool RigVerdict::slowerThanDefaults() const {
    return slowerOn(*this, &Performance::typicalStepSettlingS,
                    &Performance::typicalPlainStepSettlingS);
}

bool RigVerdict::slowerOnItsWorstSeed() const {
    return slowerOn(*this, &Performance::stepSettlingS, &Performance::plainStepSettlingS);
}

bool survives(const Performance& measured) {
    return measured.stepSettlingS && *measured.stepSettlingS <= kSettledWithinS && !measured.fell;
}

bool RigVerdict::defaultsPass() const {
    return survives(defaults);
}

bool RigVerdict::tunerPasses() const {
    return served() && !slowerThanDefaults() && !tunedDropped();
}

std::vector<std::uint64_t> heldOutSeeds(std::size_t count) {
    std::vector<std::uint64_t> seeds(count);
    std::iota(seeds.begin(), seeds.end(), std::uint64_t{101});
    return seeds;
}

namespace {

constexpr double kHeldOutDurationS = 16.0;  // long enough to see any step the tuner accepts

}  // namespace

Performance measureHeldOut(const config::RigConfig& rig, const twin::TwinParams& twin,
                           const control::ControllerGains& gains,
                           const std::vector<std::uint64_t>& seeds) {
    return measureOverSeeds(rig, twin, gains, seeds, Tests::all(), kHeldOutDurationS);
}

RigVerdict judgeTuning(const config::RigConfig& rig, const twin::TwinParams& twin, bool alsoAsked,
                       unsigned threads) {
    RigVerdict v;
    TuneRequest request;
    request.threads = threads;
    const auto started = std::chrono::steady_clock::now();
    v.fastest = tuneController(rig, twin, request);
    v.fastestTuneS =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    v.defaults = measureHeldOut(rig, twin, request.current);
    if (v.fastest.met)
        v.tuned = measureHeldOut(rig, twin, v.fastest.chosen.gains);
    if (alsoAsked && v.fastest.met && v.fastest.measured.stepSettlingS) {
        v.askedSettlingS =
            std::clamp(kAskedOverFastest * *v.fastest.measured.stepSettlingS, 0.2, 10.0);
        TuneRequest asked = request;
        asked.settlingS = v.askedSettlingS;
        v.asked = tuneController(rig, twin, asked);
    }
    return v;
}

}  // namespace ballplate::tuning
