#include <chrono>
#include <iostream>

#include <nlohmann/json.hpp>

#include "ballplate/tuning/gain_tuner.hpp"
#include "commands.hpp"
#include "sim_report.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kTuneHelp =
    R"(usage: ballplate tune [--settle S] [--overshoot P] [--twin FILE] [--rig FILE]

Designs the controller for a 10 cm step that settles within 5 mm in S seconds and overshoots
by at most P % (default 5), on the digital twin with the parameters of FILE (a twin parameter
file, {"schema_version": 1, "twin": {...}} with the keys of a scenario's "twin"; default: the
twin's defaults). Without --settle: as fast as that twin allows.

Pole placement on the ball's double integrator gives a family of PD designs; each is run on the
twin (dead time, servo slew, backlash, dead band, PWM ticks, camera rate and noise) and the one
whose step meets the request with the best push and hold is chosen. Prints JSON: the gains,
the design, the figures the search predicted, the same design measured on other noise, and the
current default gains measured beside them. Nothing is applied. Exits 3 when the request is
faster than the twin can go, with the fastest figures it reached.
)";

nlohmann::json performanceJson(const tuning::Performance& p) {
    return {{"step_settling_s", optionalJson(p.stepSettlingS)},
            {"step_overshoot_pct", optionalJson(p.stepOvershootPct)},
            {"push_settling_s", optionalJson(p.pushSettlingS)},
            {"hold_rms_mm", optionalJson(p.holdRmsMm)},
            {"max_tilt_deg", p.maxTiltDeg},
            {"fell", p.fell}};
}

nlohmann::json gainsJson(const control::ControllerGains& g) {
    return {{"kp_deg_per_cm", g.x.kpDegPerCm()},
            {"ki_deg_per_cm_s", g.x.kiDegPerCmS()},
            {"kd_deg_s_per_cm", g.x.kdDegSPerCm()},
            {"derivative_filter_s", g.x.derivativeFilterS},
            {"actuation_delay_s", g.estimator.actuationDelayS},
            {"acceleration_noise_mps2", g.estimator.accelerationNoiseMps2},
            {"bias_drift_mps2_per_root_s", g.estimator.biasDriftMps2PerRootS}};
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
    args.option("--settle", 1).option("--overshoot", 1).option("--twin", 1);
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

    const auto started = std::chrono::steady_clock::now();
    const tuning::TuneResult result = tuning::tuneController(rig, twin, request);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

    const nlohmann::json out = {
        {"request",
         {{"settle_s", optionalJson(request.settlingS)}, {"overshoot_pct", request.overshootPct}}},
        {"met", result.met},
        {"refusal", result.refusal.empty() ? nlohmann::json() : nlohmann::json(result.refusal)},
        {"gains", gainsJson(result.chosen.gains)},
        {"design", designJson(result.chosen.design)},
        {"pole_placement_alone", designJson(result.analytic)},
        {"predicted", performanceJson(result.predicted)},
        {"measured", performanceJson(result.measured)},
        {"default_gains", gainsJson(request.current)},
        {"default_gains_measured", performanceJson(result.currentMeasured)},
        {"not_better_than_defaults_on", result.notBetterOn},
        {"twin_runs", result.twinRuns},
        {"seconds", seconds}};
    std::cout << out.dump(2) << "\n";
    if (!result.met) {
        std::cerr << "ballplate tune: " << result.refusal << "\n";
        return 3;
    }
    return 0;
}

}  // namespace ballplate::app
