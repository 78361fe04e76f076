// The tuning's figures side by side with the default gains', on the default twin and three
// named twins, then over a seeded population of drawn rigs, in one run:
// `build/bench/tuning_bench [RIGS [SEED]]` (RIGS rigs drawn with SEED, 30 and 2026 unless given;
// 0 skips them).
// `build/bench/tuning_bench --write-twins RIGS DIR [SEED]` writes the drawn rigs as twin files
// (DIR/rig_00.json, …) for `ballplate sim --twin` and `ballplate tune --twin`.
// `build/bench/tuning_bench --commissioned RIGS [SEED]` judges the tuner and the default gains on
// the population only, each rig with the rig file its commissioning writes.
// `build/bench/tuning_bench --defaults RIGS [SEED]` compares the default gains with variants of
// them over RIGS rigs drawn with SEED (2026 unless given).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/common/median.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/tuning/gain_tuner.hpp"
#include "ballplate/tuning/population_check.hpp"
#include "ballplate/twin/twin_population.hpp"
#include "bench_figures.hpp"

using namespace ballplate;

namespace {

void row(const char* twinName, const char* who, const control::ControllerGains& g,
         const tuning::Performance& p) {
    std::printf("%-26s %-9s %5.2f %5.2f %5.0f %5.2f %5.2f | %6s %6s %6s %6s %6s %5s\n", twinName,
                who, g.x.kpDegPerCm(), g.x.kdDegSPerCm(), 1000 * g.estimator.actuationDelayS,
                g.estimator.accelerationNoiseMps2, g.estimator.biasDriftMps2PerRootS,
                bench::figure(p.stepSettlingS, "%.2f").c_str(),
                bench::figure(p.stepOvershootPct, "%.1f").c_str(),
                bench::figure(p.plainStepSettlingS, "%.2f").c_str(),
                bench::figure(p.pushSettlingS, "%.2f").c_str(),
                bench::figure(p.holdRmsMm, "%.2f").c_str(), p.fell ? "yes" : "no");
}

}  // namespace

double share(int count, int of) {
    return of > 0 ? 100.0 * count / of : 0.0;
}

constexpr std::uint64_t kPopulationSeed = 2026;

// The verdict again on twice its held-out seeds (101-112, the first six its own): on a rig
// whose step grazes the 5 mm band the six seeds' median can go either way, and how many
// verdicts that sways is part of the share.
tuning::RigVerdict onTwiceTheSeeds(const config::RigConfig& rig, const twin::TwinParams& twin,
                                   tuning::RigVerdict v) {
    const std::vector<std::uint64_t> seeds =
        tuning::heldOutSeeds(2 * tuning::heldOutSeeds().size());
    v.defaults = tuning::measureHeldOut(rig, twin, control::defaultControllerGains(), seeds);
    if (v.fastest.met)
        v.tuned = tuning::measureHeldOut(rig, twin, v.fastest.chosen.gains, seeds);
    return v;
}

// With `asCommissioned`, each rig runs with the rig file its commissioning writes (the servos'
// play as their sweep finds it), else with the shipped file's 0.5°.
void population(const config::RigConfig& rig, int count, std::uint64_t seed, bool asCommissioned) {
    std::printf(
        "\nPopulation: %d rigs drawn with seed %llu (latency 20-180 ms, 15-120 fps, 150-600 "
        "deg/s,\nplay 0-2 deg, band 2-12 us, trims +-1.5 deg, damping 0.1-0.6 /s, one servo's "
        "scale +-4 %%),\njudged on held-out seeds 101-106: planned / plain step settling (s), the "
        "median seed, F: dropped anywhere.\n\n",
        count, static_cast<unsigned long long>(seed));
    std::printf("Rig files: %s.\n\n", asCommissioned
                                          ? "as commissioning writes them (each servo's play, "
                                            "the ball's damping)"
                                          : "the shipped one (0.5 deg of play)");
    std::printf("%3s %-96s | %-15s | %-15s | %5s %s\n", "#", "rig", "defaults", "tuned", "asked",
                "verdict");
    int served = 0, refused = 0, slower = 0, slowerWorst = 0, dropped = 0, passes = 0,
        askedServed = 0, askedTried = 0, defaultsPass = 0, defaultsDropped = 0,
        defaultsUnsettled = 0;
    std::vector<double> tunedSteps, defaultSteps;
    double tuneSeconds = 0.0;
    int index = 0;
    int passesOnTwice = 0;
    int bolder = 0;
    for (const auto& twin : twin::drawTwins(count, seed)) {
        const config::RigConfig file =
            asCommissioned ? commission::commissionedRigFile(rig, twin) : rig;
        const tuning::RigVerdict v = tuning::judgeTuning(file, twin, true);
        const bool passesTwice = onTwiceTheSeeds(file, twin, v).tunerPasses();
        passesOnTwice += passesTwice;
        tuneSeconds += v.fastestTuneS;
        served += v.served();
        refused += !v.served();
        slower += v.served() && v.slowerThanDefaults();
        slowerWorst += v.served() && v.slowerOnItsWorstSeed();
        dropped += v.served() && v.tunedDropped();
        passes += v.tunerPasses();
        if (v.asked) {
            ++askedTried;
            askedServed += v.asked->met;
        }
        defaultsPass += v.defaultsPass();
        defaultsDropped += v.defaults.fell;
        defaultsUnsettled += !v.defaults.fell && !v.defaultsPass();
        if (v.tuned.typicalStepSettlingS && v.defaults.typicalStepSettlingS) {
            tunedSteps.push_back(*v.tuned.typicalStepSettlingS);
            defaultSteps.push_back(*v.defaults.typicalStepSettlingS);
        }
        std::string verdict = v.tunerPasses() ? "pass" : "FAIL";
        if (!v.served())
            verdict += " refused: " + v.fastest.refusal;
        if (v.served() && v.slowerThanDefaults())
            verdict += " slower";
        if (v.served() && v.tunedDropped())
            verdict += " dropped";
        if (!v.defaultsPass())
            verdict += v.defaults.fell ? "; defaults drop" : "; defaults do not settle in 8 s";
        if (passesTwice != v.tunerPasses())
            verdict += passesTwice ? "; passes on 12 seeds" : "; fails on 12 seeds";
        const control::ControllerGains& chosen = v.fastest.chosen.gains;
        if (v.served() && chosen.moveTiltShare > control::kMoveTiltShare) {
            ++bolder;
            verdict += "; bolder moves (" +
                       std::to_string(std::lround(100.0 * chosen.moveTiltShare)) + " %)";
        }
        std::printf("%3d %-96s | %6s %6s %1s | %6s %6s %1s | %5s %s\n", index++,
                    twin::describeDrawnTwin(twin).c_str(),
                    bench::figure(v.defaults.typicalStepSettlingS, "%.2f").c_str(),
                    bench::figure(v.defaults.typicalPlainStepSettlingS, "%.2f").c_str(),
                    v.defaults.fell ? "F" : "",
                    bench::figure(v.tuned.typicalStepSettlingS, "%.2f").c_str(),
                    bench::figure(v.tuned.typicalPlainStepSettlingS, "%.2f").c_str(),
                    v.tuned.fell ? "F" : "", v.asked ? (v.asked->met ? "met" : "REF") : "-",
                    verdict.c_str());
        std::fflush(stdout);
    }
    std::printf(
        "\ntune, as fast as it goes: served %.0f %%, refused %.0f %%, slower than the "
        "defaults %.0f %% (on the worst seed %.0f %%), dropped %.0f %%; passes %.0f %% "
        "(%d of %d)\n",
        share(served, count), share(refused, count), share(slower, count),
        share(slowerWorst, count), share(dropped, count), share(passes, count), passes, count);
    std::printf("served bolder moves than the shipped ones: %d of %d\n", bolder, count);
    std::printf("judged on twice the held-out seeds (101-112): passes %.0f %% (%d of %d)\n",
                share(passesOnTwice, count), passesOnTwice, count);
    std::printf("tune, asked 1.25x the time it reached: served %.0f %% (%d of %d)\n",
                share(askedServed, askedTried), askedServed, askedTried);
    std::printf(
        "default gains: settle the planned step without a drop on %.0f %% (%d of %d); "
        "drop %.0f %%, do not settle within 8 s %.0f %%\n",
        share(defaultsPass, count), defaultsPass, count, share(defaultsDropped, count),
        share(defaultsUnsettled, count));
    if (!tunedSteps.empty())
        std::printf(
            "median over the rigs of the typical planned step where both settle: tuned "
            "%.2f s, defaults %.2f s (%zu rigs)\n",
            median(tunedSteps), median(defaultSteps), tunedSteps.size());
    std::printf("a tune as fast as it goes took %.1f s on average on this machine\n",
                tuneSeconds / std::max(1, count));
}

int writeTwins(int count, const std::string& dir, std::uint64_t seed) {
    int index = 0;
    for (const auto& twin : twin::drawTwins(count, seed)) {
        char name[32];
        std::snprintf(name, sizeof name, "/rig_%02d.json", index++);
        config::writeFileAtomically(dir + name, twin::twinParamsJson(twin).dump(2) + "\n");
    }
    std::printf("%d twin files in %s\n", count, dir.c_str());
    return 0;
}

using RigFileOf = std::function<config::RigConfig(const twin::TwinParams&)>;

// Gains over drawn rigs on the held-out seeds, each rig with the rig file `fileOf` gives it:
// which survive, and the means over the rigs (an unsettled figure counts as the 8 s given).
struct OverRigs {
    int survived = 0;
    std::string failing;  // the indices of the rigs that did not survive
    double stepS = 0.0, plainS = 0.0, pushS = 0.0, holdMm = 0.0;
};

using GainsOf = std::function<control::ControllerGains(const twin::TwinParams&)>;

OverRigs overRigs(const std::vector<twin::TwinParams>& twins, const RigFileOf& fileOf,
                  const GainsOf& gainsOf) {
    OverRigs out;
    const double n = static_cast<double>(twins.size());
    for (std::size_t i = 0; i < twins.size(); ++i) {
        const tuning::Performance p =
            tuning::measureHeldOut(fileOf(twins[i]), twins[i], gainsOf(twins[i]));
        if (tuning::survives(p))
            ++out.survived;
        else  // appended piecewise: GCC 12 takes `" " + std::to_string(i)` for an overlapping copy
            out.failing.append(" ").append(std::to_string(i));
        out.stepS += p.typicalStepSettlingS.value_or(8.0) / n;
        out.plainS += p.typicalPlainStepSettlingS.value_or(8.0) / n;
        out.pushS += p.pushSettlingS.value_or(8.0) / n;
        out.holdMm += p.holdRmsMm.value_or(0.0) / n;
    }
    if (out.failing.empty())
        out.failing = " none";
    return out;
}

// The shipped default gains beside variants of them (the estimator's bias drift, gentler
// moves), on the default twin (seeds 7-18) and by their survival over the population.
int compareDefaults(const config::RigConfig& rig, int count, std::uint64_t seed) {
    struct Variant {
        const char* name;
        control::ControllerGains gains;
    };
    const control::ControllerGains shipped = control::defaultControllerGains();
    auto variant = [&](const char* name, double drift, double tiltRad) {
        control::ControllerGains g = shipped;
        g.estimator.biasDriftMps2PerRootS = drift;
        g.moveTiltPerLoopDelayRad = tiltRad;
        return Variant{name, g};
    };
    const double shippedDrift = shipped.estimator.biasDriftMps2PerRootS;
    const double shippedTiltRad = shipped.moveTiltPerLoopDelayRad;
    const std::vector<Variant> variants{{"shipped", shipped},
                                        variant("drift 0.17", 0.17, shippedTiltRad),
                                        variant("drift 0.2", 0.2, shippedTiltRad),
                                        variant("4 deg moves", shippedDrift, degToRad(4.0))};
    const auto twins = twin::drawTwins(count, seed);
    const RigFileOf asShipped = [&](const twin::TwinParams&) { return rig; };
    std::printf(
        "Default gains and variants: the default twin on seeds 7-18 (planned step worst "
        "seed, plain step,\npush, hold), then %d rigs drawn with seed %llu on seeds "
        "101-106: settled within 8 s, nothing dropped.\n\n",
        count, static_cast<unsigned long long>(seed));
    std::printf("%-18s %5s %5s | %6s %6s %6s %6s %6s | %s\n", "gains", "drift", "move", "step_s",
                "os_%", "plain", "push_s", "hold", "survive (failing rigs)");
    const std::vector<std::uint64_t>& checkSeeds = tuning::checkSeeds();
    std::optional<OverRigs> shippedOnShippedFile;  // the first variant's: reused below
    for (const Variant& v : variants) {
        const tuning::Performance p =
            tuning::measureOverSeeds(rig, {}, v.gains, checkSeeds, tuning::Tests::all(), 8.0);
        const OverRigs o =
            overRigs(twins, asShipped, [&](const twin::TwinParams&) { return v.gains; });
        if (!shippedOnShippedFile)
            shippedOnShippedFile = o;
        std::printf("%-18s %5.2f %5.1f | %6s %6s %6s %6s %6s | %.0f %% (%d of %d;%s)\n", v.name,
                    v.gains.estimator.biasDriftMps2PerRootS,
                    radToDeg(v.gains.moveTiltPerLoopDelayRad),
                    bench::figure(p.stepSettlingS, "%.2f").c_str(),
                    bench::figure(p.stepOvershootPct, "%.1f").c_str(),
                    bench::figure(p.plainStepSettlingS, "%.2f").c_str(),
                    bench::figure(p.pushSettlingS, "%.2f").c_str(),
                    bench::figure(p.holdRmsMm, "%.2f").c_str(), share(o.survived, count),
                    o.survived, count, o.failing.c_str());
        std::fflush(stdout);
    }
    // Commissioning writes each servo's play (its sweep) and the ball's damping (its rolls)
    // into the rig file, for the pulse planner and the estimator to take up; the shipped file
    // says 0.5° of play and no damping whatever the rig has.
    std::printf(
        "\nThe shipped gains on the same rigs, seeds 101-106, with the rig file as shipped, with "
        "the play\ncommissioning's sweep writes, and with its ball's damping too, then as shipped "
        "with the commands\npaced to each rig's servos, and predicting two thirds of the delay: "
        "survival, then means over\nthe rigs of the typical planned and plain step, the push (s) "
        "and the hold (mm)\n");
    struct RigFile {
        const char* name;
        RigFileOf of;  // none: the shipped file, measured above as the shipped variant
        GainsOf gainsOf;
    };
    const GainsOf shippedGains = [&](const twin::TwinParams&) { return shipped; };
    const RigFile files[] = {
        {"rig file as shipped", {}, shippedGains},
        {"play commissioned",
         [&](const twin::TwinParams& t) { return commission::withBacklashOf(rig, t); },
         shippedGains},
        {"play and damping",
         [&](const twin::TwinParams& t) { return commission::commissionedRigFile(rig, t); },
         shippedGains},
        // The change the tuner tries where the gains in use drop the ball.
        {"paced to its servos", asShipped,
         [&](const twin::TwinParams& t) { return tuning::pacedForServos(shipped, t); }},
        // The change it tries first where they miss the overshoot asked.
        {"shorter prediction", asShipped,
         [&](const twin::TwinParams&) { return tuning::withShorterPrediction(shipped); }},
    };
    for (const RigFile& file : files) {
        const OverRigs o = file.of ? overRigs(twins, file.of, file.gainsOf) : *shippedOnShippedFile;
        std::printf("%-20s %.0f %% (%d of %d;%s), step %.2f, plain %.2f, push %.2f, hold %.2f\n",
                    file.name, share(o.survived, count), o.survived, count, o.failing.c_str(),
                    o.stepS, o.plainS, o.pushS, o.holdMm);
        std::fflush(stdout);
    }
    return 0;
}

int main(int argc, char** argv) {
    if ((argc == 4 || argc == 5) && std::string(argv[1]) == "--write-twins")
        return writeTwins(std::atoi(argv[2]), argv[3],
                          argc == 5 ? std::strtoull(argv[4], nullptr, 10) : kPopulationSeed);
    if ((argc == 3 || argc == 4) && std::string(argv[1]) == "--defaults")
        return compareDefaults(config::loadRigConfig(config::findDataFile("calib/rig.json")),
                               std::atoi(argv[2]),
                               argc == 4 ? std::strtoull(argv[3], nullptr, 10) : kPopulationSeed);
    if ((argc == 3 || argc == 4) && std::string(argv[1]) == "--commissioned") {
        population(config::loadRigConfig(config::findDataFile("calib/rig.json")),
                   std::atoi(argv[2]),
                   argc == 4 ? std::strtoull(argv[3], nullptr, 10) : kPopulationSeed, true);
        return 0;
    }
    const int rigs = argc > 1 ? std::atoi(argv[1]) : 30;
    const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : kPopulationSeed;
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    struct Case {
        const char* name;
        twin::TwinParams twin;
        tuning::TuneRequest request;
    };
    Case defaults{"default (asked 1.2 s, 5 %)", {}, {}};
    defaults.request.settlingS = 1.2;
    Case slowCamera{"150 ms latency, 15 fps", {}, {}};
    slowCamera.twin.cameraLatencyS = 0.150;
    slowCamera.twin.cameraFps = 15.0;
    Case slowServos{"200 deg/s, 1.5 deg play", {}, {}};
    slowServos.twin.servoSpeedDegPerS = 200.0;
    slowServos.twin.servoBacklashDeg = 1.5;
    Case fastCamera{"60 fps, 20 ms latency", {}, {}};
    fastCamera.twin.cameraFps = 60.0;
    fastCamera.twin.cameraLatencyS = 0.020;

    std::printf(
        "10 cm planned step (settling to 5 mm, overshoot), the plain step (settling), push\n"
        "(settling), hold (RMS), on noise the search never saw (seeds 7-18); fell counts the\n"
        "circle and the sequence too. The three other twins asked \"as fast as it goes, 5 %%\n"
        "overshoot\". Gains: Kp deg/cm, Kd deg*s/cm; the estimator's prediction ms,\n"
        "acceleration noise m/s^2 and bias drift m/s^2 per root s.\n\n");
    std::printf("%-26s %-9s %5s %5s %5s %5s %5s | %6s %6s %6s %6s %6s %5s\n", "twin", "gains", "Kp",
                "Kd", "pred", "accel", "drift", "step_s", "os_%", "plain", "push_s", "hold",
                "fell");
    for (const Case& c : {defaults, slowCamera, slowServos, fastCamera}) {
        const auto started = std::chrono::steady_clock::now();
        const tuning::TuneResult r = tuning::tuneController(rig, c.twin, c.request);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        row(c.name, "defaults", c.request.current, r.currentMeasured);
        row(c.name, r.met ? "tuned" : "refused", r.chosen.gains, r.measured);
        std::string worse;
        for (const auto& t : r.notBetterOn)
            worse += " " + t;
        std::printf("%-26s %d twin runs in %.1f s%s\n", "", r.twinRuns, seconds,
                    worse.empty() ? "" : ("; not better on:" + worse).c_str());
    }
    if (rigs > 0)
        population(rig, rigs, seed, false);
    return 0;
}
