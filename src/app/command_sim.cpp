#include <cstdio>
#include <iostream>

#include "ballplate/pipeline/gains_file.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"
#include "commands.hpp"
#include "sim_report.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kSimHelp =
    R"(usage: ballplate sim --scenario FILE|NAME [--gains KP KI KD | --gains-file FILE]
                     [--seed N] [--no-estimator] [--csv FILE] [--rig FILE] [--twin FILE]

Runs the closed loop on the digital twin (camera model, controller, exact IK, servo map,
PCA9685 ticks, servos with speed limit, dead band and backlash, ball physics) and prints JSON
metrics:
  settling_s     last time outside 5 mm of the final setpoint, after the last step or push
  overshoot_pct  how far past the setpoint the ball went, in % of the step
  rms_mm         error over the last half of a hold, or over a path after its first lap
  worst_mm       the largest error over the same span
  max_tilt_deg   largest commanded tilt from level
  fell           the ball left the plate (fell_at_s says when)
Gains are per axis in operator units: KP deg/cm, KI deg/(cm*s), KD deg*s/cm.
--gains-file FILE takes every controller value from a gains file (`ballplate tune --out`
writes one): both axes, the derivative filter and the estimator's prediction and noise.
Built-in scenarios: step (10 cm step to the centre), push, circle, fast-circle (r 8 cm in
4 s), figure8, hold, sequence (four targets with 2 s dwells).
--twin FILE runs the scenario on the twin of a twin parameter file (as `ballplate tune` takes)
instead of the scenario's own.
)";

}  // namespace

int runSimCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kSimHelp;
        return 0;
    }
    CliArgs args;
    args.option("--scenario", 1).option("--gains", 3).option("--csv", 1).option("--seed", 1);
    args.option("--no-estimator", 0).option("--twin", 1).option("--gains-file", 1);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const config::RigConfig rig = loadRigFromArgs(args);
    twin::Scenario scenario = twin::resolveScenario(args.values("--scenario").at(0));
    if (args.has("--twin"))
        scenario.twin = twin::loadTwinParamsFile(args.values("--twin").at(0));
    if (args.has("--seed")) {
        const double seed = args.number("--seed");
        if (seed < 0 || seed != static_cast<double>(static_cast<long>(seed))) {
            throw UsageError("--seed must be a whole number >= 0");
        }
        scenario.seed = static_cast<std::uint64_t>(seed);
    }
    if (args.has("--gains") && args.has("--gains-file"))
        throw UsageError("give --gains or --gains-file, not both");
    control::ControllerGains gains = control::defaultControllerGains();
    if (args.has("--gains-file"))
        gains = pipeline::loadGainsFile(args.values("--gains-file").at(0));
    if (args.has("--gains")) {
        const control::PidGains axis = control::PidGains::fromOperatorUnits(
            args.number("--gains", 0), args.number("--gains", 1), args.number("--gains", 2),
            gains.x.derivativeFilterS);
        gains.x = gains.y = axis;
        if (auto problem = gains.validate(); !problem.empty())
            throw UsageError("--gains: " + problem);
    }
    control::EstimatorParams estimator;
    estimator.enabled = !args.has("--no-estimator");

    const twin::SimRun run = twin::runClosedLoop(rig, scenario, gains, estimator);
    const twin::RunMetrics metrics = twin::computeMetrics(run, scenario);
    if (args.has("--csv"))
        writeRunCsv(args.values("--csv").at(0), run);
    std::cout << metricsJson(scenario, gains, run, metrics).dump(2) << "\n";
    return 0;
}

int runHeadlessDemo(int argc, char** argv) {
    CliArgs args;
    declareRigOption(args);
    args.parse(argc, argv, 1);
    const config::RigConfig rig = loadRigFromArgs(args);
    const control::ControllerGains gains = control::defaultControllerGains();
    std::cout << "ballplate: no display, so running the digital twin headless.\n"
              << "Default gains: Kp " << gains.x.kpDegPerCm() << " deg/cm, Ki "
              << gains.x.kiDegPerCmS() << " deg/(cm*s), Kd " << gains.x.kdDegSPerCm()
              << " deg*s/cm\n\n";
    std::printf("%-9s %10s %13s %8s %13s %5s\n", "scenario", "settling_s", "overshoot_pct",
                "rms_mm", "max_tilt_deg", "fell");
    for (const char* name : {"step", "push", "hold", "circle", "figure8"}) {
        const twin::Scenario scenario = twin::builtinScenario(name);
        const twin::SimRun run = twin::runClosedLoop(rig, scenario, gains);
        const twin::RunMetrics m = twin::computeMetrics(run, scenario);
        auto show = [](const std::optional<double>& v) {
            char text[32];
            std::snprintf(text, sizeof text, v ? "%.2f" : "-", v.value_or(0.0));
            return std::string(text);
        };
        std::printf("%-9s %10s %13s %8s %13.1f %5s\n", name, show(m.settlingS).c_str(),
                    show(m.overshootPct).c_str(), show(m.rmsMm).c_str(), m.maxTiltDeg,
                    m.fell ? "yes" : "no");
    }
    const LiveRun live = runLive(rig, 10.0, 0.0);
    std::printf(
        "\nThe live pipeline (rendered camera, ChArUco pose, HSV ball, controller, IK, pulse\n"
        "planner), as the window runs it, for 10 s of twin time from a ball 7 cm off-centre:\n"
        "  held within %.2f mm RMS over the last 5 s%s; %.0f frames/s free-running,\n"
        "  %.2f ms of vision and control per frame (plate %.2f, ball %.2f)\n",
        live.rmsM * 1000, live.fell ? " (the ball fell)" : "", live.rateHz, live.totalS * 1000,
        live.plateS * 1000, live.ballS * 1000);
    std::cout
        << "\nSee `ballplate sim --help` to run one scenario with other gains, and `ballplate\n"
           "live --help` for the live pipeline. With a display, `ballplate` opens the window.\n";
    return 0;
}

}  // namespace ballplate::app
