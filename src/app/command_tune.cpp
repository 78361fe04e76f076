#include <chrono>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/common/version.hpp"
#include "ballplate/pipeline/gains_file.hpp"
#include "ballplate/tuning/gain_tuner.hpp"
#include "commands.hpp"
#include "sim_report.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kTuneHelp =
    R"(usage: ballplate tune [--settle S] [--overshoot P] [--twin FILE] [--rig FILE] [--out FILE]

Designs the controller for a 10 cm planned step that settles within 5 mm in at most S seconds
and overshoots by at most P % (default 5), on the digital twin with the parameters of FILE (a
twin parameter file, {"schema_version": 1, "twin": {...}} with the keys of a scenario's "twin";
default: the twin's defaults). Without --settle: as fast as that twin allows.

Pole placement on the ball's double integrator gives a family of PD designs; each is run on the
twin (dead time, servo slew, backlash, dead band, PWM ticks, camera rate and noise) and the one
whose step meets the request with the best push and hold is chosen; the default gains are a
candidate too. The best few are then checked on other noise with every test (planned and plain
step, push, hold, circle, sequence): the first that drops the ball nowhere and, asked for the
fastest, steps no slower than the defaults (within 5 %) is the answer. Prints JSON: the gains,
the design, the figures on that other noise (seeds 7-18; `sim --gains-file` reproduces them),
and the default gains measured beside them. Nothing is applied. --out FILE writes every tuned
value (gains, derivative filter, the estimator's prediction and noise) as a gains file for
`sim --gains-file`, the window's Load gains... and profiles. Where the rig file (--rig) is not
the twin's as commissioning writes it (each servo's play, the ball's damping), stderr and
"rig_file_misfits" say so: the gains suit the rig file as it is. Exits 3 when the request is out of
reach, naming the fastest design found (nothing is written then).
)";

nlohmann::json performanceJson(const tuning::Performance& p) {
    return {{"step_settling_s", optionalJson(p.stepSettlingS)},
            {"step_overshoot_pct", optionalJson(p.stepOvershootPct)},
            {"plain_step_settling_s", optionalJson(p.plainStepSettlingS)},
            {"plain_step_overshoot_pct", optionalJson(p.plainStepOvershootPct)},
            {"typical_step_settling_s", optionalJson(p.typicalStepSettlingS)},
            {"typical_step_overshoot_pct", optionalJson(p.typicalStepOvershootPct)},
            {"typical_plain_step_settling_s", optionalJson(p.typicalPlainStepSettlingS)},
            {"typical_plain_step_overshoot_pct", optionalJson(p.typicalPlainStepOvershootPct)},
            {"push_settling_s", optionalJson(p.pushSettlingS)},
            {"hold_rms_mm", optionalJson(p.holdRmsMm)},
            {"max_tilt_deg", p.maxTiltDeg},
            {"fell", p.fell},
            {"circle_and_sequence_ran", p.pathsRan}};
}

nlohmann::json gainsJson(const control::ControllerGains& g) {
    nlohmann::json json = {{"kp_deg_per_cm", g.x.kpDegPerCm()},
                           {"ki_deg_per_cm_s", g.x.kiDegPerCmS()},
                           {"kd_deg_s_per_cm", g.x.kdDegSPerCm()},
                           {"derivative_filter_s", g.x.derivativeFilterS},
                           {"actuation_delay_s", g.estimator.actuationDelayS},
                           {"acceleration_noise_mps2", g.estimator.accelerationNoiseMps2},
                           {"bias_drift_mps2_per_root_s", g.estimator.biasDriftMps2PerRootS},
                           {"held_bias_drift_share", g.estimator.heldBiasDriftShare},
                           {"move_tilt_per_loop_delay_deg", radToDeg(g.moveTiltPerLoopDelayRad)},
                           {"move_tilt_share_pct", 100.0 * g.moveTiltShare}};
    if (g.tiltRateLimitRadPerS)
        json["tilt_rate_limit_deg_per_s"] = radToDeg(*g.tiltRateLimitRadPerS);
    return json;
}

nlohmann::json designJson(const tuning::SecondOrderDesign& d) {
    return {{"damping_ratio", d.dampingRatio},
            {"natural_frequency_rad_s", d.naturalFrequencyRadPerS},
            {"settling_s", d.settlingS()},
            {"overshoot_pct", d.overshootPct()}};
}

}  // namespace

int runTuneCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kTuneHelp;
        return 0;
    }
    CliArgs args;
    args.option("--settle", 1).option("--overshoot", 1).option("--twin", 1).option("--out", 1);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const config::RigConfig rig = loadRigFromArgs(args);
    tuning::TuneRequest request;
    if (args.has("--settle"))
        request.settlingS = args.numberIn("--settle", 0.2, 10.0);
    request.overshootPct = args.has("--overshoot") ? args.numberIn("--overshoot", 0.0, 50.0) : 5.0;
    const twin::TwinParams twin = args.has("--twin")
                                      ? twin::loadTwinParamsFile(args.values("--twin").at(0))
                                      : twin::TwinParams{};

    // Gains suit the rig only as far as the rig file does: a twin commissioning wrote beside a
    // rig file it never wrote (the shipped one's 0.5° play on a rig with 1.9°) is tuned for a
    // loop that will not know the rig's play.
    const std::vector<std::string> misfits = commission::rigFileMisfits(rig, twin);
    for (const std::string& misfit : misfits)
        std::cerr << "ballplate tune: " << misfit << "\n";
    if (!misfits.empty())
        std::cerr << "ballplate tune: the gains suit the rig file as it is; `ballplate commission "
                     "--write` writes the rig's own\n";
    const auto started = std::chrono::steady_clock::now();
    const tuning::TuneResult result = tuning::tuneController(rig, twin, request);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

    nlohmann::json out = {
        {"request",
         {{"settle_s", optionalJson(request.settlingS)}, {"overshoot_pct", request.overshootPct}}},
        {"met", result.met},
        {"refusal", result.refusal.empty() ? nlohmann::json() : nlohmann::json(result.refusal)},
        {"gains", gainsJson(result.chosen.gains)},
        {"design", result.chosen.designed ? designJson(result.chosen.design) : nlohmann::json()},
        {"pole_placement_alone", designJson(result.analytic)},
        {"predicted", performanceJson(result.predicted)},
        {"measured", performanceJson(result.measured)},
        {"default_gains", gainsJson(request.current)},
        {"default_gains_measured", performanceJson(result.currentMeasured)},
        {"not_better_than_defaults_on", result.notBetterOn},
        {"gains_in_use_kept", result.chosen.inUse},
        {"twin_runs", result.twinRuns},
        {"seconds", seconds},
        {"rig_file_misfits", misfits},
        {"gains_file", nullptr}};
    if (result.met && args.has("--out")) {
        std::ostringstream note;
        note.precision(3);
        note << "tuned by ballplate " << common::appVersion() << " on "
             << (args.has("--twin") ? "the twin " + args.values("--twin").at(0)
                                    : std::string("the default twin"))
             << ", asked "
             << (request.settlingS ? std::to_string(*request.settlingS).substr(0, 4) + " s"
                                   : std::string("as fast as it goes"))
             << " with at most " << request.overshootPct << " % overshoot; planned step "
             << result.measured.stepSettlingS.value_or(-1.0) << " s on seeds 7-18";
        pipeline::saveGainsFile(args.values("--out").at(0), result.chosen.gains, note.str());
        out["gains_file"] = args.values("--out").at(0);
    }
    std::cout << out.dump(2) << "\n";
    if (!result.met) {
        std::cerr << "ballplate tune: " << result.refusal << "\n";
        if (args.has("--out"))
            std::cerr << "ballplate tune: nothing written to " << args.values("--out").at(0)
                      << "\n";
        return 3;
    }
    return 0;
}

}  // namespace ballplate::app
