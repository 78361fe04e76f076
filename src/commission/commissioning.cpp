#include "ballplate/commission/commissioning.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"
#include "two_sided.hpp"

namespace ballplate::commission {
namespace {

constexpr std::pair<Step, const char*> kStepNames[] = {{Step::ServoCheck, "servos"},
                                                       {Step::Level, "level"},
                                                       {Step::ServoMaps, "maps"},
                                                       {Step::Timing, "timing"},
                                                       {Step::Ball, "ball"}};

nlohmann::json triple(const std::array<double, 3>& values) {
    return {values[0], values[1], values[2]};
}

void endLevel(PlateProbe& probe, const config::RigConfig& rig) {
    if (const auto level = rig.servoMap().pulsesUsFor(rig.levelServoRad())) {
        probe.command(level.value());  // sent before any frame is read
        try {
            probe.still(detail::kSettleS, 1);
        } catch (const std::exception&) {
            // A camera that failed has failed: the level command is out all the same.
        }
    }
}

}  // namespace

std::vector<Step> allSteps() {
    std::vector<Step> steps;
    for (const auto& [step, name] : kStepNames)
        steps.push_back(step);
    return steps;
}

std::string stepName(Step step) {
    for (const auto& [s, name] : kStepNames) {
        if (s == step)
            return name;
    }
    return "?";
}

std::optional<Step> stepNamed(const std::string& name) {
    for (const auto& [step, n] : kStepNames) {
        if (name == n)
            return step;
    }
    return std::nullopt;
}

twin::TwinParams CommissionReport::identifiedTwin(const twin::TwinParams& base) const {
    twin::TwinParams p = base;
    // The rig file carries the trims and maps found, so the twin's servos match it exactly.
    p.servoTrimErrorDeg = {0.0, 0.0, 0.0};
    p.servoPulseScale = {1.0, 1.0, 1.0};
    p.servoPulseOffsetUs = {0.0, 0.0, 0.0};
    p.servoChannels = {-1, -1, -1};
    p.servoReversed = {false, false, false};
    p.linkLatencyS = 0.5 * roundTripS;
    if (timing) {
        p.servoSpeedDegPerS = timing->slewDegPerS;
        p.cameraLatencyS = std::max(0.0, timing->cameraLatencyS);
        p.cameraFps = 1.0 / timing->frameIntervalS;
    }
    const std::optional<std::array<double, 3>> play = maps    ? std::optional(maps->playDeg)
                                                      : level ? std::optional(level->playDeg)
                                                              : std::nullopt;
    if (play) {
        // The play seen on reversals is the dead band plus the gears' backlash.
        double backlash = 0.0;
        for (int leg = 0; leg < 3; ++leg)
            backlash += backlashFromPlayDeg((*play)[leg], after.servos[leg]) / 3.0;
        p.servoBacklashDeg = backlash;
    }
    if (ball) {
        p.ballRollingFraction = std::clamp(ball->rollingFraction, 0.4, 1.0);
        p.rollingDampingPerS = ball->dampingPerS;
    }
    return p;
}

config::RigConfig commissionedRigFile(const config::RigConfig& rig, const twin::TwinParams& twin) {
    return withRollingDampingOf(withBacklashOf(rig, twin), twin);
}

std::vector<std::string> rigFileMisfits(const config::RigConfig& file,
                                        const twin::TwinParams& twin) {
    // Beyond a sweep's own scatter of the play, and a damping that moves an 8 cm circle by
    // about a tenth of a millimetre.
    constexpr double kPlayToleranceDeg = 0.3;
    constexpr double kDampingTolerancePerS = 0.05;
    const config::RigConfig measured = commissionedRigFile(file, twin);
    std::vector<std::string> misfits;
    char line[160];
    for (std::size_t i = 0; i < file.servos.size(); ++i) {
        const double inFile = file.servos[i].backlashDeg, onTwin = measured.servos[i].backlashDeg;
        if (std::abs(inFile - onTwin) > kPlayToleranceDeg) {
            std::snprintf(line, sizeof line,
                          "servo %zu's play is %.2f deg in the rig file, %.2f deg on the twin",
                          i + 1, inFile, onTwin);
            misfits.emplace_back(line);
        }
    }
    const double twinDampingPerS = *measured.rollingDampingPerS;
    if (!file.rollingDampingPerS && twinDampingPerS > kDampingTolerancePerS) {
        std::snprintf(line, sizeof line,
                      "the rig file has no ball damping measured; the twin's ball slows at %.2f /s",
                      twinDampingPerS);
        misfits.emplace_back(line);
    } else if (file.rollingDampingPerS &&
               std::abs(*file.rollingDampingPerS - twinDampingPerS) > kDampingTolerancePerS) {
        std::snprintf(line, sizeof line,
                      "the ball's damping is %.2f /s in the rig file, %.2f /s on the twin",
                      *file.rollingDampingPerS, twinDampingPerS);
        misfits.emplace_back(line);
    }
    return misfits;
}

namespace {

// Runs one step on `report.after`, recording what it found; why it stopped the run, if it did.
std::string runStep(Step step, PlateProbe& probe, CommissionReport& report,
                    const Operator& person) {
    switch (step) {
        case Step::ServoCheck: {
            const auto check = checkServos(probe, report.after);
            if (!check)
                return check.error();
            report.servoCheck = check.value();
            if (check.value().allRight())
                return {};
            std::string what;
            for (const std::string& finding : check.value().findings)
                what += (what.empty() ? "" : "; ") + finding;
            if (!check.value().fixed)
                return what + " (no consistent fix: check the wiring)";
            if (!person.acceptServoFix(check.value().findings, *check.value().fixed))
                return what + " (agree to the fix to go on)";
            report.after = *check.value().fixed;
            probe.clearHeightDatum();  // "level" now commands another pose
            return {};
        }
        case Step::Level: {
            const auto trims = findLevelTrims(probe, report.after);
            if (!trims)
                return trims.error();
            report.level = trims.value();
            report.after = trims.value().trimmed;
            return {};
        }
        case Step::ServoMaps: {
            const auto maps = fitServoMaps(probe, report.after);
            if (!maps)
                return maps.error();
            report.maps = maps.value();
            report.after = maps.value().fitted;
            return {};
        }
        case Step::Timing: {
            const auto timing = measureTiming(probe, report.after, report.roundTripS);
            if (!timing)
                return timing.error();
            report.timing = timing.value();
            // Kept with the rig, for a camera whose frames carry no stamps of their own.
            report.after.cameraLatencyS = timing.value().cameraLatencyS;
            return {};
        }
        case Step::Ball: {
            endLevel(probe, report.after);  // a level plate to put the ball on
            if (!person.placeBallAtCentre())
                return "the ball was not put on the plate";
            const auto ball = fitBallRoll(probe, report.after, person.placeBallAtCentre);
            if (!ball)
                return ball.error();
            report.ball = ball.value();
            // Kept with the rig: the estimator and the feedforward make up the ball's own loss of
            // speed, which the plate's offset estimate otherwise chases round every path.
            report.after.rollingDampingPerS = rigFileDampingPerS(ball.value().dampingPerS);
            return {};
        }
    }
    return {};
}

}  // namespace

CommissionReport commissionRig(PlateProbe& probe, const config::RigConfig& rig,
                               const std::vector<Step>& steps, double roundTripS,
                               const Operator& asked) {
    // Waiting for the operator reads no frames: the plate is held meanwhile, never left to the
    // firmware's watchdog (which would alarm and refuse the step's later commands).
    Operator person = asked;
    person.takeBallOff = [&probe, &asked] { return probe.holdWhile(asked.takeBallOff); };
    person.placeBallAtCentre = [&probe, &asked] {
        return probe.holdWhile(asked.placeBallAtCentre);
    };
    CommissionReport report;
    report.before = rig;
    report.after = rig;
    report.roundTripS = roundTripS;
    const double startS = probe.nowS();
    const bool plateSteps =
        std::any_of(steps.begin(), steps.end(), [](Step s) { return s != Step::Ball; });
    if (plateSteps && !person.takeBallOff())
        report.failure =
            "the ball must be off the plate for the servo, level, map and timing steps";
    probe.setStopCheck(person.wantsToStop);
    for (const Step step : steps) {
        if (!report.failure.empty())
            break;  // the ball stayed on the plate
        person.stepStarts(step);
        probe.setProgress([&person, step](int done, int planned, double elapsedS) {
            person.progress(step, done, planned, elapsedS);
        });
        std::string why;
        try {
            why = runStep(step, probe, report, person);
        } catch (const std::exception& e) {
            why = e.what();  // stopped by the operator, an unplugged camera, a source that ended
        }
        if (!why.empty())
            report.failure = stepName(step) + ": " + why;
        else
            person.stepEnds(step, report);
    }
    probe.setProgress(nullptr);
    probe.setStopCheck(nullptr);  // levelling needs frames
    endLevel(probe, report.after);
    report.durationS = probe.nowS() - startS;
    std::string names;
    for (const Step step : steps)  // appended piecewise: GCC 12 warns of an overlapping copy
        names.append(names.empty() ? "" : ",").append(stepName(step));
    common::logEvent(
        report.succeeded() ? common::LogLevel::Info : common::LogLevel::Warning, "commission",
        "commissioning " + names +
            (report.succeeded() ? ": every step ran" : ": stopped: " + report.failure));
    return report;
}

CommissionReport commissionOnSeat(safety::Seat& seat, PlateProbe& probe,
                                  const config::RigConfig& rig, const std::vector<Step>& steps,
                                  double roundTripS, const Operator& person) {
    if (!seat.armForRun()) {
        CommissionReport report;
        report.before = report.after = rig;
        report.failure = "stopped before it began: " + seat.fault();
        return report;
    }
    Operator watched = person;
    watched.wantsToStop = [&seat, &person] {
        return safety::isLatched(seat.arming()) || (person.wantsToStop && person.wantsToStop());
    };
    CommissionReport report = commissionRig(probe, rig, steps, roundTripS, watched);
    if (safety::isLatched(seat.arming()) && report.failure.find(seat.fault()) == std::string::npos)
        report.failure += (report.failure.empty() ? "" : "; ") + seat.fault();
    return report;
}

nlohmann::json commissionReportJson(const CommissionReport& r) {
    nlohmann::json out = {{"succeeded", r.succeeded()},
                          {"duration_s", r.durationS},
                          {"link_round_trip_s", r.roundTripS}};
    if (!r.failure.empty())
        out["failure"] = r.failure;
    if (r.servoCheck) {
        out["servos"] = {{"all_right", r.servoCheck->allRight()},
                         {"findings", r.servoCheck->findings},
                         {"moved_servo", r.servoCheck->movedServo},
                         {"moved_deg", triple(r.servoCheck->movedDeg)},
                         {"fix_available", r.servoCheck->fixed.has_value()}};
    }
    if (r.level) {
        out["level"] = {{"iterations", r.level->iterations},
                        {"initial_tilt_deg", r.level->initialTiltDeg},
                        {"residual_tilt_deg", r.level->residualTiltDeg},
                        {"pwm_step_tilt_deg", r.level->pwmStepTiltDeg},
                        {"spread_deg", r.level->spreadDeg},
                        {"correction_deg", triple(r.level->correctionDeg)},
                        {"play_deg", triple(r.level->playDeg)}};
    }
    if (r.maps) {
        out["maps"] = {{"poses", r.maps->poses},
                       {"level_pulse_us", triple(r.maps->levelPulseUs)},
                       {"us_per_deg", triple(r.maps->usPerDeg)},
                       {"residual_before_us", triple(r.maps->residualBeforeUs)},
                       {"residual_after_us", triple(r.maps->residualAfterUs)},
                       {"play_deg", triple(r.maps->playDeg)},
                       {"backlash_deg", triple({r.maps->fitted.servos[0].backlashDeg,
                                                r.maps->fitted.servos[1].backlashDeg,
                                                r.maps->fitted.servos[2].backlashDeg})}};
    }
    if (r.timing) {
        out["timing"] = {{"end_to_end_s", r.timing->endToEndS},
                         {"actuator_dead_time_s", r.timing->actuatorDeadTimeS},
                         {"camera_latency_s", r.timing->cameraLatencyS},
                         {"from_frame_timestamps", r.timing->fromFrameTimestamps},
                         {"slew_deg_per_s", r.timing->slewDegPerS},
                         {"frame_interval_s", r.timing->frameIntervalS},
                         {"frame_jitter_s", r.timing->frameJitterS},
                         {"steps", r.timing->steps},
                         {"ramp_frames", r.timing->rampFrames}};
    }
    if (r.ball) {
        out["ball"] = {{"rolling_fraction", r.ball->rollingFraction},
                       {"damping_per_s", r.ball->dampingPerS},
                       {"residual_m", r.ball->residualM},
                       {"rolls", r.ball->rolls},
                       {"frames", r.ball->frames}};
    }
    return out;
}

namespace {

// Throws ConfigError unless `path`'s folder exists and may be written to.
void requireWritableFolder(const std::string& path) {
    const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
    std::error_code error;
    if (!std::filesystem::is_directory(folder, error) || ::access(folder.c_str(), W_OK) != 0)
        throw config::ConfigError(path + ": its folder does not exist or cannot be written");
}

}  // namespace

bool writeCommissionFiles(const CommissionReport& report, const std::string& rigPath,
                          const std::string& twinPath) {
    if (!report.succeeded())
        throw config::ConfigError("commissioning did not finish (" + report.failure +
                                  "): no file written");
    const nlohmann::json twinJson = twin::twinParamsJson(report.identifiedTwin());
    // Check both before writing either, so a failure leaves both files as they were.
    config::parseRigConfig(config::rigConfigJson(report.after), rigPath);
    twin::parseTwinParams(twinJson, twinPath.empty() ? "twin file" : twinPath);
    requireWritableFolder(rigPath);
    if (!twinPath.empty())
        requireWritableFolder(twinPath);
    // The new twin file first: if the rig file then fails, the rig file the rig runs on is
    // still the old one, with no backup made of it.
    if (!twinPath.empty())
        config::writeFileAtomically(twinPath, twinJson.dump(2) + "\n");
    return config::saveRigConfig(rigPath, report.after);
}

}  // namespace ballplate::commission
