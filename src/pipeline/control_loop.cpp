#include "ballplate/pipeline/control_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/units.hpp"

#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// The detector's defaults, for the rig's ball.
vision::BallDetectorSettings ballSettingsFor(const config::RigConfig& rig) {
    vision::BallDetectorSettings settings;
    settings.ballRadiusM = rig.ballRadiusM;
    return settings;
}

// The estimator knows the rig's ball, how it rolls there, and the servos' response as the
// twin's defaults do.
control::EstimatorParams estimatorFor(const config::RigConfig& rig) {
    control::EstimatorParams params;
    params.servoResponseS = twin::TwinParams{}.servoResponseS;
    return twin::estimatorOnRig(rig, params);
}

}  // namespace

std::optional<control::MoveLimits> moveLimitsFor(const config::RigConfig& rig, bool planned) {
    if (!planned)
        return std::nullopt;
    // The servos as the twin's defaults know them (MG996R: speed and response).
    const twin::TwinParams servos;
    return control::MoveLimits::forRig(rig.tiltLimitRad, servos.servoSpeedDegPerS,
                                       servos.servoResponseS);
}

ControlLoop::ControlLoop(const config::RigConfig& rig, const vision::PlateBoard& board,
                         const vision::CameraCalibration& camera, std::unique_ptr<FrameFeed> feed)
    : rig_(rig),
      board_(board),
      camera_(camera),
      sharedCamera_(std::make_shared<const vision::CameraCalibration>(camera)),
      reach_(rig.reachableTilt()),
      seat_(safety::Supervisor::global().open("control loop")),
      ballSettings_(ballSettingsFor(rig)),
      eye_(board, camera, ballSettings_),
      controller_(reach_, control::defaultControllerGains(), estimatorFor(rig)),
      planner_(rig),
      // Never ask for the ball where it would fall off.
      target_(rig.geometry.plateRadiusM - 2.0 * rig.ballRadiusM) {
    good_ = LoopSettings::forRig(rig);
    controller_.setTiltLimit(good_.tiltLimitRad);
    controller_.setMoveLimits(moveLimitsFor(rig_, good_.plannedMoves));
    primePlanner();
    setFeed(std::move(feed));
}

ControlLoop::~ControlLoop() = default;

void ControlLoop::setFeed(std::unique_ptr<FrameFeed> feed) {
    if (attached_ && attached_->kind() == rig::RigKind::Serial)
        seat_->disarm("the source changed under " + attached_->name() +
                      ": the plate is held level until you choose Level");
    feed_ = std::move(feed);
    twin_ = dynamic_cast<TwinFeed*>(feed_.get());
    forgetPlate();
    lastTickS_ = -1.0;
    lastGoodNowS_ = 0.0;
    target_.reset();  // a new clock: paths start again
    controller_.disable();
    if (twin_ && !attached_)
        primePlanner();  // a new twin's servos rest at level
}

void ControlLoop::attachRig(std::unique_ptr<rig::Rig> rig) {
    detachRig();
    attached_ = std::move(rig);
    rigWatch_.start(*attached_);
    seat_->hold(attached_);
    controller_.disable();
    primePlanner();
}

void ControlLoop::primePlanner() {
    // The planner takes its first plan as where the servos rest; the twin starts level and the
    // firmware boots to level, so that is the first plan. (Without it the planner takes a first
    // command of 7° as already reached and never leads the play: the plate stops 0.5° short.)
    planner_.reset();
    if (const auto level = reach_.solve({}))
        (void)planner_.plan(level.value());
    lastSentTilt_ = {};
}

void ControlLoop::detachRig() {
    seat_->release();
    if (attached_)
        attached_->deactivate();
    attached_.reset();
    primePlanner();
}

void ControlLoop::raiseFault(const std::string& why) {
    seat_->fault(why);
    controller_.disable();
}

void ControlLoop::clearFault() {
    if (attached_)
        rigWatch_.clearing(*attached_, lastGoodNowS_);
    seat_->clear();
}

void ControlLoop::holdLevel() {
    LoopSnapshot ignored;
    send({}, lastGoodNowS_, &ignored);
}

void ControlLoop::watchRig(double nowS) {
    if (attached_ && rigWatch_.check(*attached_, *seat_, nowS))
        primePlanner();  // the servos rest at neutral now: plan from there
    if (safety::isLatched(seat_->arming()))
        controller_.disable();
}

LoopMode ControlLoop::effectiveMode() {
    // A real plate moves only for what a camera sees of it: never for the twin's ball or a
    // recording's.
    const bool realRig = attached_ && attached_->kind() == rig::RigKind::Serial;
    const bool live = feed_ && feed_->kind() == FeedKind::Camera;
    const safety::Arming arming = seat_->follow(
        good_.mode != LoopMode::Level, !realRig || live,
        realRig ? attached_->name() + " moves only from a live camera; this source is " +
                      feedName() + ": the plate is held level"
                : std::string());
    if (arming != safety::Arming::Armed)
        controller_.disable();
    const LoopMode mode = arming == safety::Arming::Armed ? good_.mode : LoopMode::Level;
    if (mode != loggedMode_) {
        static constexpr const char* kNames[] = {"Level", "Manual", "Balance"};
        common::logEvent(common::LogLevel::Info, "loop",
                         std::string("mode: ") + kNames[static_cast<int>(mode)] + " (was " +
                             kNames[static_cast<int>(loggedMode_)] + ")");
        loggedMode_ = mode;
    }
    return mode;
}

void ControlLoop::setCalibration(const vision::CameraCalibration& camera) {
    camera_ = camera;
    sharedCamera_ = std::make_shared<const vision::CameraCalibration>(camera);
    eye_.setCamera(camera_);
    forgetPlate();
}

void ControlLoop::forgetPlate() {
    eye_.reset();
    lastUsablePlate_ = {};
    // Another camera or lens model, another view of level: on the rig the operator captures it
    // again with the plate levelled. The twin knows its own from where its camera is.
    level_.use(twin_ ? std::optional(twin_->levelReference()) : std::nullopt);
    tellEyeTheLevel();
}

void ControlLoop::tellEyeTheLevel() {
    std::optional<cv::Vec3d> normal;
    if (const auto& level = level_.reference())  // the print faces out along the board's −z
        normal = level->boardToCamera * cv::Vec3d(0, 0, -1);
    eye_.setLevelNormal(normal);
}

void ControlLoop::captureLevelReference(int frames) {
    if (level_.start(lastUsablePlate_, lastCommandTilt_, lastSentTilt_, frames))
        tellEyeTheLevel();
}

std::vector<rig::Rig*> ControlLoop::rigs() {
    std::vector<rig::Rig*> out;
    if (attached_)
        out.push_back(attached_.get());
    if (twin_)
        out.push_back(&twin_->rig());
    return out;
}

void ControlLoop::levelAndStop() {
    controller_.disable();
    LoopSnapshot ignored;
    send({}, lastGoodNowS_, &ignored);  // level as the operator trimmed it
    if (twin_) {  // let the twin's servos get there, so "closed" means "level"
        Frame frame;
        for (int i = 0; i < 10; ++i)
            twin_->next(&frame);
    } else {
        feed_.reset();  // releases the camera
    }
    detachRig();
}

void ControlLoop::applySettings(const LoopSettings& settings, LoopSnapshot* snapshot) {
    std::string problem = settings.validate();
    if (problem.empty() && settings.tiltLimitRad > rig_.tiltLimitRad + 1e-12)
        problem = "tilt limit is above the rig's " +
                  std::to_string(radToDeg(rig_.tiltLimitRad)).substr(0, 4) + " degrees";
    if (!problem.empty()) {
        snapshot->settingsProblem = problem;  // the last good settings drive this tick
        return;
    }
    vision::BallDetectorSettings ball = settings.ball;
    ball.ballRadiusM = rig_.ballRadiusM;  // the rig's ball, not the operator's to change
    if (!(ball == ballSettings_)) {
        ballSettings_ = ball;
        eye_.setBallSettings(ballSettings_);
    }
    if (!(settings.gains == controller_.gains()))
        controller_.setGains(settings.gains);
    if (settings.plannedMoves != controller_.moveLimits().has_value())
        controller_.setMoveLimits(moveLimitsFor(rig_, settings.plannedMoves));
    controller_.setTiltLimit(settings.tiltLimitRad);
    planner_.setTrimsUs(settings.trimUs);
    good_ = settings;
}

ControlLoop::Command ControlLoop::decide(LoopMode mode, const control::BallMeasurement& ball,
                                         const control::Setpoint& setpoint, double nowS) {
    const LoopSettings& settings = good_;
    Command command;
    switch (mode) {
        case LoopMode::Balance: {
            if (!controller_.enabled())
                controller_.enable(lastSentTilt_, ball, setpoint);
            const control::ControlOutput out = controller_.update(ball, setpoint, nowS);
            command.tilt = out.tilt;
            command.saturated = out.saturated;
            break;
        }
        case LoopMode::Manual: {
            controller_.disable();
            command.tilt = reach_.clamp(
                kinematics::limitTiltFromLevel(settings.manualTilt, settings.tiltLimitRad));
            command.saturated = command.tilt.alphaRad != settings.manualTilt.alphaRad ||
                                command.tilt.betaRad != settings.manualTilt.betaRad;
            break;
        }
        case LoopMode::Level:
            controller_.disable();
            break;
    }
    return command;
}

void ControlLoop::send(const Command& command, double nowS, LoopSnapshot* snapshot) {
    snapshot->commandTilt = command.tilt;
    lastCommandTilt_ = command.tilt;
    snapshot->commandSaturated = command.saturated;
    const auto ik = reach_.solve(command.tilt);
    if (!ik) {
        snapshot->commandProblem = ik.error();
        return;  // the previous command stays; nothing unchecked is sent
    }
    const auto plan = planner_.plan(ik.value());
    if (!plan) {
        snapshot->commandProblem = plan.error();
        return;
    }
    // The planner has trimmed, ticked and range-checked these; this is the last guard.
    const std::array<double, 3> pulses = plan.value().pulsesUs;
    for (int leg = 0; leg < 3; ++leg) {
        const auto& servo = reach_.servos().calibration(leg);
        if (!std::isfinite(pulses[leg]) || pulses[leg] < servo.pulseMinUs ||
            pulses[leg] > servo.pulseMaxUs) {
            snapshot->commandProblem = "servo " + std::to_string(leg + 1) + " pulse out of range";
            return;
        }
        snapshot->servoDeg[leg] = radToDeg(ik.value().servoRad[leg]);
    }
    if (controller_.enabled())
        controller_.reportSentTilt(plan.value().expectedTilt);
    lastSentTilt_ = plan.value().expectedTilt;
    const auto writeStart = Clock::now();
    for (rig::Rig* rig : rigs())
        rig->write(pulses, nowS);
    snapshot->timings.sendS = secondsSince(writeStart);
    snapshot->pulsesUs = pulses;
}

void ControlLoop::drawOverlay(const vision::PlateObservation& plate, const LoopSettings& settings,
                              LoopSnapshot* snapshot) const {
    ImageOverlay& o = snapshot->overlay;
    o.markerCorners = plate.markerPixels;
    o.boardCorners = plate.cornerPixels;
    if (!plate.found)
        return;
    const cv::Point2d c = board_.plateCentreInBoardM;
    auto board = [&](double xM, double yM, double upM) {
        // Plate (+y up, +z out of the print) → board (+y down the print, +z into it).
        return cv::Point3f(static_cast<float>(c.x + xM), static_cast<float>(c.y - yM),
                           static_cast<float>(-upM));
    };
    std::vector<cv::Point3f> points = {board(0, 0, 0), board(0.05, 0, 0), board(0, 0.05, 0),
                                       board(0, 0, 0.05)};
    const int outlineSteps = 72;
    for (int i = 0; i < outlineSteps; ++i) {
        const double a = 2.0 * kPi * i / outlineSteps;
        points.push_back(
            board(board_.plateRadiusM * std::cos(a), board_.plateRadiusM * std::sin(a), 0));
    }
    points.push_back(board(snapshot->setpoint.xM, snapshot->setpoint.yM, 0));
    const std::vector<control::PathPoint> path = settings.target.outline();
    for (const auto& p : path)
        points.push_back(board(p.xM, p.yM, 0));
    std::vector<cv::Point2f> pixels;
    cv::projectPoints(points, plate.rvec, plate.tvec, cv::Mat(camera_.cameraMatrix),
                      cv::Mat(camera_.distortion), pixels);
    std::copy(pixels.begin(), pixels.begin() + 4, o.axes.begin());
    o.axesValid = true;
    o.plateOutline.assign(pixels.begin() + 4, pixels.begin() + 4 + outlineSteps);
    o.setpoint = pixels[4 + outlineSteps];
    o.setpointValid = true;
    o.path.assign(pixels.begin() + 5 + outlineSteps, pixels.end());
}

void ControlLoop::perceive(const Frame& frame, LoopSnapshot* s, vision::BallObservation* ball) {
    const auto work = Clock::now();
    const vision::PlateInFrame plate = eye_.plate(frame.image, frame.exposureS);
    const vision::PlateObservation& usable = plate.usable;
    s->plateFound = usable.found;
    s->plateProblem = plate.problem;
    s->plateRvec = usable.rvec;
    s->plateTvec = usable.tvec;
    lastUsablePlate_ = usable;
    plateFresh_ = plate.tracked.state == vision::TrackedPlate::State::Fresh;
    if (level_.reference() && usable.found) {
        s->measuredTiltValid = true;
        s->measuredTilt = level_.reference()->tiltOf(usable);
    }
    s->timings.plateS = secondsSince(work);

    const auto ballStart = Clock::now();
    *ball = eye_.ball(frame.image, usable);
    if (good_.wantMask)
        s->mask = eye_.ballMask(frame.image);
    s->ballFound = ball->found;
    s->ballProblem = ball->reason;
    s->ballXM = ball->plateM.x;
    s->ballYM = ball->plateM.y;
    s->overlay.ballFound = ball->found;
    s->overlay.ballCentre = cv::Point2f(ball->imageCentre);
    s->overlay.ballRadiusPx = static_cast<float>(ball->radiusPx);
    s->overlay.ballExpectedRadiusPx = static_cast<float>(ball->expectedRadiusPx);
    s->timings.ballS = secondsSince(ballStart);
}

void ControlLoop::describe(const Frame& frame, LoopSnapshot* s) {
    drawOverlay(lastUsablePlate_, good_, s);
    s->tick = ++ticks_;
    s->timeS = frame.availableS;
    // The rate on the wall clock: what the operator sees, and what a busy GUI would slow.
    const double wallS = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
    // Smoothing the interval, not its inverse: the mean of 1/dt is biased high by jitter.
    if (lastTickS_ >= 0.0 && wallS > lastTickS_) {
        const double interval = wallS - lastTickS_;
        meanIntervalS_ = meanIntervalS_ > 0.0 ? 0.95 * meanIntervalS_ + 0.05 * interval : interval;
    }
    lastTickS_ = wallS;
    s->fps = meanIntervalS_ > 0.0 ? 1.0 / meanIntervalS_ : 0.0;
    s->frame = frame.image;
    s->camera = sharedCamera_;
    s->source = feed_->name();
    s->feedKind = feed_->kind();
    s->fault = seat_->fault();
    s->arming = seat_->arming();
    s->armingReason = seat_->reason();
    s->stopped = s->arming != safety::Arming::Armed && s->arming != safety::Arming::Level;
    rig::Rig* active = attached_ ? attached_.get() : (twin_ ? &twin_->rig() : nullptr);
    if (active) {
        s->link = active->health();
        s->rigName = active->name();
        s->rigKind = active->kind();
    }
    if (twin_) {
        const auto& t = twin_->twin();
        s->twinBallOnPlate = t.ballOnPlate();
        s->twinBallXM = t.ball().xM;
        s->twinBallYM = t.ball().yM;
        s->twinPlateTilt = {t.platePose().alphaRad, t.platePose().betaRad};
    }
}

void ControlLoop::listenForSetpoints(std::shared_ptr<SetpointListener> listener) {
    setpoints_ = std::move(listener);
    if (setpoints_)
        common::logEvent(common::LogLevel::Info, "setpoints",
                         "listening on UDP " + setpoints_->address().text());
}

TargetSettings ControlLoop::targetNow(double nowS, LoopSnapshot* s) {
    TargetSettings target = good_.target;
    if (!setpoints_)
        return target;
    setpoints_->poll(nowS);
    s->setpointSource = setpoints_->describe(nowS);
    // Only a fixed point gives way: a path, drawn path or sequence the operator chose runs on.
    const bool fixedPoint =
        !target.trajectory && target.drawnPath.empty() && target.sequence.empty();
    if (fixedPoint && setpoints_->latest())
        target.point = {setpoints_->latest()->xM, setpoints_->latest()->yM};
    return target;
}

std::optional<LoopSnapshot> ControlLoop::tick(const LoopSettings& settings) {
    LoopSnapshot s;
    applySettings(settings, &s);
    const auto start = Clock::now();
    Frame frame;
    if (!feed_ || !feed_->next(&frame))
        return std::nullopt;
    const auto work = Clock::now();
    s.timings.captureS = std::chrono::duration<double>(work - start).count();
    const double nowS = frame.availableS;
    lastGoodNowS_ = nowS;
    watchRig(nowS);

    vision::BallObservation ball;
    perceive(frame, &s, &ball);

    const auto controlStart = Clock::now();
    control::BallMeasurement measurement;
    measurement.seen = ball.found;
    measurement.xM = ball.plateM.x;
    measurement.yM = ball.plateM.y;
    measurement.timeS = frame.exposureS;
    if (s.measuredTiltValid && plateFresh_)
        measurement.plateTilt = s.measuredTilt;
    s.mode = effectiveMode();
    target_.take(targetNow(nowS, &s), nowS);  // a new target (and sequence) starts now
    target_.learnLaps(good_.learnLaps);
    controller_.setLapsLearnt(target_.learning());
    if (s.mode == LoopMode::Balance)
        target_.observe(nowS, measurement);
    s.setpoint = target_.at(nowS);
    target_.describe(nowS, &s);
    if (level_.observe(lastUsablePlate_, lastSentTilt_, s.mode, &s)) {
        tellEyeTheLevel();
        if (const auto fit = level_.stillFitPx())  // this camera's own noise, measured
            eye_.setCornerNoisePx(*fit);
    }
    s.cornerNoisePx = level_.stillFitPx();
    s.poseFitLimitPx = eye_.poseFitLimitPx();
    const control::Setpoint led = target_.aimAt(nowS + controller_.setpointLeadS());
    send(decide(s.mode, measurement, led, nowS), nowS, &s);
    s.reference = controller_.referenceAt(s.setpoint, nowS);
    s.moveLoopDelayS = controller_.loopDelayS();
    if (const auto& move = controller_.move(); move && controller_.enabled()) {
        s.moveDurationS = move->durationS();
        s.moveLeftS = std::max(0.0, move->endS() - nowS);
    }
    s.timings.controlS = secondsSince(controlStart) - s.timings.sendS;
    s.timings.totalS = secondsSince(work);
    s.timings.endToEndS = nowS - frame.exposureS + s.timings.totalS;
    describe(frame, &s);
    return s;
}

}  // namespace ballplate::pipeline
