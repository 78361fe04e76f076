#include "ballplate/control/sequence.hpp"

#include <cmath>
#include <stdexcept>

namespace ballplate::control {
namespace {

// Times are sums of frame intervals: 1.8 + 1.0 must count as 2.8.
constexpr double kTimeSlackS = 1e-9;

TargetRecord recordStartedAt(double startS) {
    TargetRecord record;
    record.startS = startS;
    return record;
}

}  // namespace

std::string SequenceTarget::validate() const {
    if (path) {
        if (auto problem = path->validate(); !problem.empty())
            return "path: " + problem;
        if (laps < 1 || laps > 1000)
            return "laps must be 1..1000";
    } else if (!std::isfinite(point.xM) || !std::isfinite(point.yM)) {
        return "point must be finite";
    }
    if (!std::isfinite(toleranceM) || toleranceM <= 0.0 || toleranceM > 0.1)
        return "tolerance must be in (0, 0.1] m";
    if (!std::isfinite(dwellS) || dwellS < 0.0 || dwellS > 600.0)
        return "dwell must be 0..600 s";
    if (!std::isfinite(timeoutS) || timeoutS <= 0.0 || timeoutS > 3600.0)
        return "time-out must be in (0, 3600] s";
    return {};
}

SequenceRunner::SequenceRunner(std::vector<SequenceTarget> targets, double startS)
    : targets_(std::move(targets)) {
    for (std::size_t i = 0; i < targets_.size(); ++i) {
        if (auto problem = targets_[i].validate(); !problem.empty())
            throw std::invalid_argument("target " + std::to_string(i + 1) + ": " + problem);
    }
    if (!targets_.empty())
        records_.push_back(recordStartedAt(startS));
}

void SequenceRunner::advance(double nowS) {
    ++current_;
    inside_ = false;
    if (!finished())
        records_.push_back(recordStartedAt(nowS));
}

void SequenceRunner::observe(double nowS, const BallMeasurement& ball) {
    if (finished())
        return;
    const SequenceTarget& target = targets_[current_];
    TargetRecord& record = records_.back();
    const double elapsed = nowS - record.startS;
    if (target.path) {
        if (elapsed >= target.laps * target.path->periodS - kTimeSlackS) {
            record.doneS = nowS;
            advance(nowS);
        } else if (elapsed >= target.timeoutS - kTimeSlackS) {
            record.timedOut = true;
            advance(nowS);
        }
        return;
    }
    const bool inside = ball.seen && std::hypot(ball.xM - target.point.xM,
                                                ball.yM - target.point.yM) <= target.toleranceM;
    if (inside && !inside_)
        record.enteredS = nowS;
    inside_ = inside;
    if (inside && nowS - *record.enteredS >= target.dwellS - kTimeSlackS) {
        record.doneS = nowS;
        advance(nowS);
    } else if (elapsed >= target.timeoutS - kTimeSlackS) {
        record.timedOut = true;
        advance(nowS);
    }
}

Setpoint SequenceRunner::setpointAt(double timeS) const {
    if (targets_.empty())
        return {};
    const std::size_t index = finished() ? targets_.size() - 1 : current_;
    const SequenceTarget& target = targets_[index];
    if (!target.path)
        return {target.point.xM, target.point.yM};
    const double endS = target.laps * target.path->periodS;
    const double t = timeS - records_[index].startS;
    if (finished() || t >= endS) {
        const Setpoint end = trajectorySetpoint(*target.path, endS);
        return {end.xM, end.yM};
    }
    return trajectorySetpoint(*target.path, std::max(0.0, t));
}

bool SequenceRunner::succeeded() const {
    for (const auto& r : records_) {
        if (r.timedOut)
            return false;
    }
    return true;
}

}  // namespace ballplate::control
