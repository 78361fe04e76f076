#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/commission/on_the_twin.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/capture_feed.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "ballplate/twin/digital_twin.hpp"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kCommissionHelp =
    R"(usage: ballplate commission [--steps LIST] [--fix] [--write] [--twin-out FILE] [--rig FILE]
         (on the twin)     [--twin FILE] [--speed X] [--no-frame-stamps]
         (on a real rig)   --port P --camera SOURCE --calib FILE --level FILE [--yes]

Measures the rig with its own camera and fits the twin to it. Steps, in this order (--steps
picks some, comma-separated; default all):
  servos  each channel steps a few degrees: which servo it moves and which way
  level   the horn-level angles (trims) that make "level" level, to the PCA9685's pulse steps
  maps    each servo's pulse <-> angle map from a 27-pose sweep, and the play on reversals
  timing  dead time, servo slew, camera latency, frame interval and jitter
  ball    the ball's rolling fraction and damping from four rolls
A miswired or reversed servo stops the run unless --fix (the corrected file is then used; on a
real rig, write it and let the link make the firmware's channels match before running again).
With --write the rig file (--rig, default the shipped one) is replaced (the old one kept as
.bak) and --twin-out gets a twin parameter file for 'ballplate sim --twin' and 'tune --twin';
nothing is written unless every step ran. The plate ends level whatever happens.

On the twin (the default), FILE is the twin parameter file of the rig to find (the "hidden"
rig; default the twin's defaults) and the report also compares each value with it. --speed 1
runs in real time, 0 as fast as the computer goes (default 0). --no-frame-stamps drops the
frames' exposure stamps, as a camera without them would.

On a real rig: the serial port of the firmware, the camera (device or index), its calibration
and the level reference captured with a spirit level. The run asks (on the terminal) to take the
ball off and to put it at the centre; --yes answers for you.

Prints JSON: each step's findings, the time the run took on the rig's clock, "identified_twin"
and, on the twin, "against_truth". Exits 3 when a step stopped the run.
)";

std::vector<commission::Step> stepsFrom(const CliArgs& args) {
    if (!args.has("--steps"))
        return commission::allSteps();
    std::vector<commission::Step> steps;
    std::stringstream list(args.values("--steps").at(0));
    std::string name;
    while (std::getline(list, name, ',')) {
        const auto step = commission::stepNamed(name);
        if (!step)
            throw UsageError("--steps: unknown step '" + name +
                             "' (servos, level, maps, timing, ball)");
        steps.push_back(*step);
    }
    // Each step builds on the ones before it: run them in their order whatever the list's.
    std::vector<commission::Step> ordered;
    for (const commission::Step step : commission::allSteps()) {
        if (std::find(steps.begin(), steps.end(), step) != steps.end())
            ordered.push_back(step);
    }
    return ordered;
}

// Each identified value against the twin it was measured on (errors common to all three
// horns are left out of trims and maps: they raise the plate, which the camera cannot see).
nlohmann::json againstTruth(const commission::CommissionReport& r, const config::RigConfig& told,
                            const twin::TwinParams& truth) {
    nlohmann::json out;
    if (r.level || r.maps) {
        std::array<double, 3> offDeg{};
        double common = 0.0;
        std::array<kinematics::ServoCalibration, 3> t{};
        auto pulseAt = [](const kinematics::ServoCalibration& s, double gammaDeg) {
            return s.pulseAtZeroDegUs + s.usPerDeg * (s.hornLevelDeg + s.direction * gammaDeg);
        };
        for (int leg = 0; leg < 3; ++leg) {
            t[leg] = twin::trueServoCalibration(told, truth, leg);
            offDeg[leg] = (pulseAt(r.after.servos[leg], 0) - pulseAt(t[leg], 0)) / t[leg].usPerDeg;
            common += offDeg[leg] / 3.0;
        }
        nlohmann::json trims = nlohmann::json::array(), maps = nlohmann::json::array();
        for (int leg = 0; leg < 3; ++leg) {
            trims.push_back(offDeg[leg] - common);
            double worst = 0.0;
            for (double g = -15.0; g <= 15.0; g += 1.0) {
                const double off =
                    pulseAt(r.after.servos[leg], g) - pulseAt(t[leg], g) - common * t[leg].usPerDeg;
                worst = std::max(worst, std::abs(off));
            }
            maps.push_back(worst);
        }
        out["trim_error_deg"] = trims;
        out["common_horn_error_deg"] = common;
        out["map_worst_error_us_within_15_deg"] = maps;
    }
    if (r.timing) {
        const double actuator = truth.linkLatencyS + 0.5 / truth.pwmFrequencyHz;
        out["dead_time_s"] = {{"found", r.timing->endToEndS},
                              {"true", actuator + truth.cameraLatencyS}};
        out["camera_latency_s"] = {{"found", r.timing->cameraLatencyS},
                                   {"true", truth.cameraLatencyS}};
        out["slew_deg_per_s"] = {{"found", r.timing->slewDegPerS},
                                 {"true", truth.servoSpeedDegPerS}};
        out["camera_fps"] = {{"found", 1.0 / r.timing->frameIntervalS}, {"true", truth.cameraFps}};
    }
    if (r.ball) {
        out["ball_rolling_fraction"] = {{"found", r.ball->rollingFraction},
                                        {"true", truth.ballRollingFraction}};
        out["rolling_damping_per_s"] = {{"found", r.ball->dampingPerS},
                                        {"true", truth.rollingDampingPerS}};
    }
    return out;
}

bool askOperator(const std::string& request, bool assumeYes) {
    std::cerr << request << (assumeYes ? " (--yes)\n" : " — press Enter when done, q to stop: ");
    if (assumeYes)
        return true;
    std::string answer;
    return static_cast<bool>(std::getline(std::cin, answer)) && answer != "q";
}

int finish(const commission::CommissionReport& report, nlohmann::json out, const CliArgs& args,
           const std::string& rigPath) {
    out["identified_twin"] = twin::twinParamsJson(report.identifiedTwin())["twin"];
    if (args.has("--write") && report.succeeded()) {
        const std::string twinPath = args.text("--twin-out", "");
        const bool kept = commission::writeCommissionFiles(report, rigPath, twinPath);
        out["written"] = {
            {"rig", rigPath},
            {"rig_backup", kept ? nlohmann::json(rigPath + ".bak") : nlohmann::json()},
            {"twin", twinPath}};
    }
    std::cout << out.dump(2) << "\n";
    if (!report.succeeded()) {
        std::cerr << "commissioning stopped at " << report.failure << "; no file written\n";
        return 3;
    }
    return 0;
}

}  // namespace

int runCommissionCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kCommissionHelp;
        return 0;
    }
    CliArgs args;
    args.option("--steps", 1)
        .option("--fix", 0)
        .option("--write", 0)
        .option("--twin-out", 1)
        .option("--twin", 1)
        .option("--speed", 1)
        .option("--no-frame-stamps", 0)
        .option("--port", 1)
        .option("--camera", 1)
        .option("--calib", 1)
        .option("--level", 1)
        .option("--yes", 0);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const std::string rigPath = args.text("--rig", config::findDataFile("calib/rig.json"));
    const config::RigConfig rig = config::loadRigConfig(rigPath);
    const std::vector<commission::Step> steps = stepsFrom(args);
    const pipeline::TwinAssets assets = pipeline::loadTwinAssets();

    if (!args.has("--port")) {
        if (args.has("--camera") || args.has("--level") || args.has("--yes"))
            throw UsageError("--camera, --level and --yes are for a real rig (--port)");
        const twin::TwinParams truth = args.has("--twin")
                                           ? twin::loadTwinParamsFile(args.values("--twin").at(0))
                                           : twin::TwinParams{};
        pipeline::TwinFeed feed(rig, truth, assets.board, assets.camera,
                                args.numberOr("--speed", 0.0));
        commission::WithoutFrameStamps unstamped(feed);
        pipeline::FrameFeed& frames = args.has("--no-frame-stamps")
                                          ? static_cast<pipeline::FrameFeed&>(unstamped)
                                          : static_cast<pipeline::FrameFeed&>(feed);
        commission::PlateProbe probe(frames, feed.rig(), rig, assets.board, assets.camera,
                                     feed.levelReference());
        const commission::Operator person = commission::operatorOnTheTwin(feed, args.has("--fix"));
        const auto report =
            commission::commissionRig(probe, rig, steps, feed.rig().health().roundTripS, person);
        nlohmann::json out = commission::commissionReportJson(report);
        out["rig"] = "digital twin";
        out["against_truth"] = againstTruth(report, rig, truth);
        return finish(report, out, args, rigPath);
    }

    if (args.has("--twin") || args.has("--no-frame-stamps") || args.has("--speed"))
        throw UsageError("--twin, --speed and --no-frame-stamps are for the digital twin");
    if (!args.has("--camera") || !args.has("--calib") || !args.has("--level"))
        throw UsageError("a real rig needs --camera, --calib and --level");
    pipeline::CaptureFeed camera(args.values("--camera").at(0));
    const vision::CameraCalibration calibration =
        vision::loadCameraCalibration(args.values("--calib").at(0)).scaledTo(camera.obtainedSize());
    const vision::LevelReference level = vision::loadLevelReference(args.values("--level").at(0));
    const std::string port = args.values("--port").at(0);
    // The seat claims the port before it opens: a stop from any thread reaches this run.
    const auto seat = safety::Supervisor::global().openOnPort("commissioning", port);
    auto held = std::make_shared<rig::SerialRig>(port, rig::SerialRigOptions::forRig(rig));
    rig::SerialRig& serial = *held;
    if (!serial.activate())
        throw config::ConfigError(serial.name() + ": " + serial.health().lastError);
    seat->hold(held);
    commission::PlateProbe probe(camera, serial, rig, assets.board, calibration, level);
    const bool yes = args.has("--yes");
    commission::Operator person;
    person.takeBallOff = [yes] { return askOperator("Take the ball off the plate", yes); };
    person.placeBallAtCentre = [yes] {
        return askOperator("Put the ball at rest at the centre of the plate", yes);
    };
    // The firmware's channels cannot change under a running link: the fix is written for the
    // next run, where the link offers to make the firmware match it.
    person.acceptServoFix = [](const std::vector<std::string>&, const config::RigConfig&) {
        return false;
    };
    const auto report =
        commission::commissionOnSeat(*seat, probe, rig, steps, serial.health().roundTripS, person);
    seat->release();
    serial.deactivate();
    nlohmann::json out = commission::commissionReportJson(report);
    out["rig"] = serial.name();
    if (report.servoCheck && report.servoCheck->fixed && args.has("--fix") && args.has("--write")) {
        const bool kept = config::saveRigConfig(rigPath, *report.servoCheck->fixed);
        out["written"] = {
            {"rig", rigPath},
            {"rig_backup", kept ? nlohmann::json(rigPath + ".bak") : nlohmann::json()}};
        std::cerr << "the corrected rig file is written; connect again and let the link make "
                     "the firmware's channels match it, then run the remaining steps\n";
    }
    return finish(report, out, args, rigPath);
}

}  // namespace ballplate::app
