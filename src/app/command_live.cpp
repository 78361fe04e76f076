#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "ballplate/common/median.hpp"
#include "ballplate/pipeline/loop_service.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kLiveHelp =
    R"(usage: ballplate live [--seconds S] [--speed X] [--rig FILE] [--setpoints [HOST:]PORT]

Runs the live pipeline headless on the digital twin, exactly as the GUI's worker thread runs it:
the twin's rendered camera, ChArUco pose, HSV ball detection, the controller, IK and the pulse
planner, holding the ball at the centre. Prints JSON:
  ticks, wall_s, rate_hz   loop ticks and their rate on the wall clock
  stage_ms                 median time per stage (plate, ball, control, send, total)
  rms_mm                   ball error over the second half of the run
  fell                     the ball left the plate
  setpoints, last_setpoint_m   with --setpoints: what was heard, and the last setpoint
--setpoints listens for setpoints as UDP datagrams of JSON, {"x_m": 0.03, "y_m": -0.02} in
plate metres, on PORT of 127.0.0.1 (or of HOST); the ball follows them, bad datagrams are
counted and ignored, and with none for 0.5 s the last point is held. Port 0 takes a free one;
the address listened on is printed on standard error at the start.
--seconds is twin time (default 10). --speed 1 runs in real time (the camera's 30 fps),
0 as fast as the computer allows (default 1).
)";

}  // namespace

LiveRun runLive(const config::RigConfig& rig, double seconds, double speed,
                const std::optional<pipeline::ListenAddress>& listen) {
    const pipeline::TwinAssets assets = pipeline::loadTwinAssets();
    auto loop = std::make_unique<pipeline::ControlLoop>(rig, assets.board, assets.camera,
                                                        pipeline::makeTwinFeed(rig, assets, speed));
    if (listen) {
        auto listener =
            std::make_shared<pipeline::SetpointListener>(*listen, rig.geometry.plateRadiusM);
        std::cerr << "ballplate: taking setpoints from UDP " << listener->address().text()
                  << std::endl;
        loop->listenForSetpoints(listener);
    }
    pipeline::LoopService service(std::move(loop), pipeline::LoopSettings{});
    const auto start = std::chrono::steady_clock::now();
    std::thread worker([&] { service.run(); });

    std::vector<double> plate, ball, control, send, total, errors;
    bool fell = false;
    double lastTimeS = 0.0;
    std::string setpoints;
    std::optional<control::PathPoint> lastSetpoint;
    while (lastTimeS < seconds) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        auto snapshot = service.snapshots().take();
        if (!snapshot)
            continue;
        lastTimeS = snapshot->timeS;
        plate.push_back(snapshot->timings.plateS);
        ball.push_back(snapshot->timings.ballS);
        control.push_back(snapshot->timings.controlS);
        send.push_back(snapshot->timings.sendS);
        total.push_back(snapshot->timings.totalS);
        fell = fell || !snapshot->twinBallOnPlate;
        setpoints = snapshot->setpointSource;
        lastSetpoint = control::PathPoint{snapshot->setpoint.xM, snapshot->setpoint.yM};
        if (snapshot->timeS > seconds / 2)
            errors.push_back(std::hypot(snapshot->twinBallXM - snapshot->setpoint.xM,
                                        snapshot->twinBallYM - snapshot->setpoint.yM));
    }
    LiveRun run;
    run.ticks = service.ticks();
    run.wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    service.stop();
    worker.join();
    double sumSquares = 0.0;
    for (double e : errors)
        sumSquares += e * e;
    run.rateHz = run.ticks / run.wallS;
    run.twinS = lastTimeS;
    run.plateS = median(plate);
    run.ballS = median(ball);
    run.controlS = median(control);
    run.sendS = median(send);
    run.totalS = median(total);
    run.rmsM = errors.empty() ? 0.0 : std::sqrt(sumSquares / errors.size());
    run.fell = fell;
    run.setpoints = setpoints;
    run.lastSetpoint = lastSetpoint;
    return run;
}

int runLiveCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kLiveHelp;
        return 0;
    }
    CliArgs args;
    args.option("--seconds", 1).option("--speed", 1).option("--setpoints", 1);
    declareRigOption(args);
    args.parse(argc, argv, 2);
    const config::RigConfig rig = loadRigFromArgs(args);
    const double seconds = args.has("--seconds") ? args.number("--seconds") : 10.0;
    const double speed = args.has("--speed") ? args.number("--speed") : 1.0;
    if (!(seconds > 0.0) || !(speed >= 0.0))
        throw UsageError("--seconds must be > 0 and --speed >= 0");

    std::optional<pipeline::ListenAddress> listen;
    if (args.has("--setpoints"))
        listen = pipeline::ListenAddress::parse(args.values("--setpoints").at(0));
    const LiveRun run = runLive(rig, seconds, speed, listen);
    auto ms = [](double s) { return std::round(s * 1e5) / 100.0; };
    nlohmann::json out = {{"ticks", run.ticks},
                          {"wall_s", std::round(run.wallS * 1000) / 1000},
                          {"rate_hz", std::round(run.rateHz * 100) / 100},
                          {"twin_s", run.twinS},
                          {"stage_ms",
                           {{"plate", ms(run.plateS)},
                            {"ball", ms(run.ballS)},
                            {"control", ms(run.controlS)},
                            {"send", ms(run.sendS)},
                            {"total", ms(run.totalS)}}},
                          {"rms_mm", std::round(run.rmsM * 1e5) / 100},
                          {"fell", run.fell}};
    if (listen) {
        out["setpoints"] = run.setpoints;
        out["last_setpoint_m"] =
            run.lastSetpoint ? nlohmann::json::array({run.lastSetpoint->xM, run.lastSetpoint->yM})
                             : nlohmann::json();
    }
    std::cout << out.dump(2) << "\n";
    return run.fell ? 1 : 0;
}

}  // namespace ballplate::app
