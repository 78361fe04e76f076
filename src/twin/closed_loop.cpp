#include "ballplate/twin/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "ballplate/actuation/pulse_planner.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/control/ball_controller.hpp"
#include "ballplate/control/lap_learner.hpp"
#include "ballplate/twin/camera_model.hpp"
#include "ballplate/twin/digital_twin.hpp"
#include "ballplate/twin/rendered_eye.hpp"
#include "ballplate/twin/twin_rig.hpp"

namespace ballplate::twin {
namespace {

constexpr double kRecordIntervalS = 0.010;

void requireFitsRig(const config::RigConfig& rig, const Scenario& scenario) {
    const double radius = rig.geometry.plateRadiusM;
    auto check = [&](double x, double y, const char* what) {
        if (std::hypot(x, y) > radius) {
            std::ostringstream message;
            message << "scenario " << scenario.name << ": " << what << " (" << x << ", " << y
                    << ") m is off the plate (radius " << radius << " m)";
            throw config::ConfigError(message.str());
        }
    };
    check(scenario.initialBall.xM, scenario.initialBall.yM, "initial ball");
    for (const auto& change : scenario.setpoints)
        check(change.xM, change.yM, "setpoint");
    for (const auto& target : scenario.sequence) {
        if (target.path) {
            check(std::abs(target.path->centreXM) + target.path->radiusM,
                  std::abs(target.path->centreYM) + target.path->radiusM, "sequence path extent");
        } else {
            check(target.point.xM, target.point.yM, "sequence target");
        }
    }
    if (scenario.trajectory) {
        const auto& spec = scenario.trajectory->spec;
        check(std::abs(spec.centreXM) + spec.radiusM, std::abs(spec.centreYM) + spec.radiusM,
              "trajectory extent");
    }
}

}  // namespace

control::EstimatorParams estimatorOnRig(const config::RigConfig& rig,
                                        control::EstimatorParams estimator) {
    estimator.ballRadiusM = rig.ballRadiusM;  // the rig's ball, whatever the caller's default
    estimator.rollingDampingPerS = rig.rollingDampingPerS;
    return estimator;
}

SimRun runClosedLoop(const config::RigConfig& rig, const Scenario& scenario,
                     const control::ControllerGains& gains,
                     const control::EstimatorParams& estimator) {
    requireFitsRig(rig, scenario);
    const kinematics::ReachableTilt reach = rig.reachableTilt();
    actuation::PulsePlanner planner(rig);
    DigitalTwin twin(rig, scenario.twin);
    twin.setBall(scenario.initialBall);
    twin::TwinRig plate(twin);  // the same seam the real rig sits behind
    plate.activate();
    CameraModel camera(scenario.twin, scenario.seed);
    std::shared_ptr<RenderedEye> eye;
    if (scenario.renderedCamera) {
        eye = std::make_shared<RenderedEye>(
            vision::loadPlateBoard(config::findDataFile("calib/plate_board.json")),
            vision::loadCameraCalibration(config::findDataFile("calib/twin_camera.yml")),
            rig.geometry.neutralHeightM, rig.ballRadiusM, scenario.twin.cameraImageNoiseLevels,
            scenario.seed);
        camera.setEye([eye](const DigitalTwin& t) { return eye->look(t); });
    }
    control::BallController controller(reach, gains, estimatorOnRig(rig, estimator));
    if (scenario.plannedMoves)
        controller.setMoveLimits(control::MoveLimits::forRig(
            rig.tiltLimitRad, scenario.twin.servoSpeedDegPerS, scenario.twin.servoResponseS));
    // A sequence decides its targets by where the camera sees the ball; otherwise the clock.
    std::optional<control::SequenceRunner> sequence;
    if (!scenario.sequence.empty())
        sequence.emplace(scenario.sequence, 0.0);
    auto pathAt = [&](double timeS) {
        return sequence ? sequence->setpointAt(timeS) : scenario.setpointAt(timeS);
    };
    // Learning laps: the loops aim at the path plus what earlier laps taught; the error is
    // always taken from the path itself.
    std::optional<control::LapLearner> laps;
    if (scenario.learnLaps && scenario.trajectory)
        laps.emplace(scenario.trajectory->spec.periodS);
    auto lapTimeOf = [&](double timeS) { return timeS - scenario.trajectory->startS; };
    auto targetAt = [&](double timeS) {
        return laps ? laps->aimAt(pathAt(timeS), lapTimeOf(timeS)) : pathAt(timeS);
    };
    controller.setLapsLearnt(laps.has_value());
    controller.enable({}, {}, targetAt(0.0));

    SimRun run;
    std::size_t nextPush = 0;
    double nextRecordS = 0.0;
    long recordIndex = 0;
    kinematics::Tilt lastCommand;

    while (true) {
        double next = std::min({camera.nextExposureS(), nextRecordS, scenario.durationS});
        if (auto available = camera.nextAvailableS())
            next = std::min(next, *available);
        if (nextPush < scenario.pushes.size())
            next = std::min(next, scenario.pushes[nextPush].timeS);
        plate.advanceTo(next);
        const double now = twin.timeS();

        while (nextPush < scenario.pushes.size() && scenario.pushes[nextPush].timeS <= now) {
            twin.pushBall(scenario.pushes[nextPush].dvxMps, scenario.pushes[nextPush].dvyMps);
            ++nextPush;
        }
        while (camera.nextAvailableS() && *camera.nextAvailableS() <= now) {
            const control::BallMeasurement seen = camera.take();
            if (sequence)
                sequence->observe(now, seen);
            if (laps)
                laps->observe(lapTimeOf(seen.timeS), pathAt(seen.timeS), seen);
            const control::ControlOutput out =
                controller.update(seen, targetAt(now + controller.setpointLeadS()), now);
            ++run.controlSteps;
            const auto ik = reach.solve(out.tilt);
            const auto plan =
                ik ? planner.plan(ik.value()) : Result<actuation::PulsePlan>::failure(ik.error());
            if (plan) {
                controller.reportSentTilt(plan.value().expectedTilt);
                plate.write(plan.value().pulsesUs, now);
                lastCommand = out.tilt;
            } else {
                ++run.ikFailures;  // keep the previous command; nothing unchecked is sent
            }
        }
        if (camera.nextExposureS() <= now)
            camera.expose(twin);
        if (nextRecordS <= now) {
            const auto& pose = twin.platePose();
            run.samples.push_back({now,
                                   twin.ball(),
                                   laps ? pathAt(now) : controller.referenceAt(targetAt(now), now),
                                   lastCommand,
                                   {pose.alphaRad, pose.betaRad},
                                   pose,
                                   twin.registerPulsesUs()});
            nextRecordS = ++recordIndex * kRecordIntervalS;
        }
        if (!twin.ballOnPlate()) {
            run.fellAtS = twin.fellAtS();
            break;
        }
        if (now >= scenario.durationS)
            break;
    }
    if (sequence) {
        run.sequence = sequence->records();
        run.sequenceFinished = sequence->finished();
    }
    return run;
}

std::vector<CameraFrame> cameraFrames(const SimRun& run, double fps) {
    std::vector<CameraFrame> frames;
    if (run.samples.empty())
        return frames;
    const double frameS = 1.0 / fps;
    std::size_t i = 0;
    for (int k = 0; k * frameS <= run.samples.back().timeS + 1e-9; ++k) {
        while (i + 1 < run.samples.size() && run.samples[i + 1].timeS <= k * frameS + 1e-9)
            ++i;
        const SimSample& s = run.samples[i];
        frames.push_back({&s, !run.fellAtS || s.timeS < *run.fellAtS});
    }
    return frames;
}

}  // namespace ballplate::twin
