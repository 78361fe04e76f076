#include "ballplate/pipeline/target_runner.hpp"

#include <algorithm>
#include <cmath>

namespace ballplate::pipeline {
namespace {

// A lap shorter than this (a dot, a scribble walked fast) is mostly the loop's own delay: what
// comes back each lap there is not the path's.
constexpr double kLeastDrawnLapS = 1.0;

}  // namespace

void TargetRunner::take(const TargetSettings& target, double nowS) {
    if (target_ && *target_ == target)
        return;
    target_ = target;
    startS_ = nowS;
    sequence_.reset();
    if (!target.sequence.empty())
        sequence_.emplace(target.sequence, nowS);
    drawnLoop_.reset();
    if (!target.drawnPath.empty())
        drawnLoop_.emplace(control::drawnPathLoop(target.drawnPath, target.drawnPathSpeedMps));
    startLearning();
}

void TargetRunner::learnLaps(bool on) {
    if (on == learnLaps_)
        return;
    learnLaps_ = on;
    startLearning();
}

void TargetRunner::startLearning() {
    laps_.reset();
    if (!learnLaps_ || !target_ || !target_->sequence.empty())
        return;
    if (target_->trajectory) {
        laps_.emplace(target_->trajectory->periodS);
    } else if (drawnLoop_ && target_->drawnPathSpeedMps > 0.0) {
        // A drawn path is walked round at its speed: its lap is its length at that speed.
        const double lapS = drawnLoop_->lapS(target_->drawnPathSpeedMps);
        if (lapS >= kLeastDrawnLapS)
            laps_.emplace(lapS);
    }
}

void TargetRunner::observe(double nowS, const control::BallMeasurement& ball) {
    if (sequence_)
        sequence_->observe(nowS, ball);
    // The error from the path where the ball was seen, not from the aim.
    if (laps_)
        laps_->observe(ball.timeS - startS_, at(ball.timeS), ball);
}

control::Setpoint TargetRunner::aimAt(double nowS) const {
    if (!laps_)
        return at(nowS);
    return keptOnPlate(laps_->aimAt(at(nowS), nowS - startS_));
}

control::Setpoint TargetRunner::keptOnPlate(control::Setpoint sp) const {
    const double r = std::hypot(sp.xM, sp.yM);
    if (r > mostRadiusM_) {
        sp.xM *= mostRadiusM_ / r;
        sp.yM *= mostRadiusM_ / r;
    }
    return sp;
}

control::Setpoint TargetRunner::at(double nowS) const {
    const TargetSettings& target = *target_;
    const double t = nowS - startS_;
    control::Setpoint sp = target.point;
    sp.vxMps = sp.vyMps = sp.axMps2 = sp.ayMps2 = 0.0;
    if (sequence_)
        sp = sequence_->setpointAt(nowS);
    else if (target.trajectory)
        sp = control::trajectorySetpoint(*target.trajectory, t);
    else if (drawnLoop_)
        sp = drawnLoop_->at(target.drawnPathSpeedMps * std::max(0.0, t), target.drawnPathSpeedMps);
    return keptOnPlate(sp);
}

void TargetRunner::describe(double nowS, LoopSnapshot* s) const {
    if (!target_)
        return;
    s->targetElapsedS = nowS - startS_;
    s->targetKind = sequence_             ? TargetKind::Sequence
                    : target_->trajectory ? TargetKind::Path
                    : drawnLoop_          ? TargetKind::DrawnPath
                                          : TargetKind::Point;
    s->path = target_->trajectory;
    s->drawnPathPoints = static_cast<int>(target_->drawnPath.size());
    s->drawnPathSpeedMps = target_->drawnPathSpeedMps;
    s->lapsLearnt = laps_ ? laps_->lapsLearnt() : -1;
    if (!sequence_)
        return;
    s->sequenceTargets = static_cast<int>(sequence_->targets().size());
    s->sequenceIndex = static_cast<int>(sequence_->currentIndex());
    s->sequenceFinished = sequence_->finished();
    s->sequenceSucceeded = sequence_->succeeded();
    const auto& records = sequence_->records();
    s->sequenceTargetS = records.empty() ? 0.0 : nowS - records.back().startS;
    s->sequenceElapsedS = records.empty() ? 0.0 : nowS - records.front().startS;
    if (s->sequenceFinished && !records.empty())
        s->sequenceElapsedS = records.back().doneS.value_or(nowS) - records.front().startS;
}

}  // namespace ballplate::pipeline
