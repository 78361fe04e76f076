#include "ballplate/control/move_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

namespace ballplate::control {
namespace {

constexpr double kStopStepS = 0.001;
constexpr double kLongestStopS = 10.0;

bool finite(const Setpoint& s) {
    return std::isfinite(s.xM) && std::isfinite(s.yM) && std::isfinite(s.vxMps) &&
           std::isfinite(s.vyMps) && std::isfinite(s.axMps2) && std::isfinite(s.ayMps2);
}

void add(Setpoint& sum, const Setpoint& part) {
    sum.xM += part.xM;
    sum.yM += part.yM;
    sum.vxMps += part.vxMps;
    sum.vyMps += part.vyMps;
    sum.axMps2 += part.axMps2;
    sum.ayMps2 += part.ayMps2;
}

// A stop from velocity `v` and acceleration `a` at the limits: the acceleration turns against
// the motion at the jerk limit, holds at the acceleration limit, and eases back to zero as the
// speed runs out. Offsets from where the stop starts, every kStopStepS.
std::vector<Setpoint> stopFrom(Eigen::Vector2d v, Eigen::Vector2d a, const MoveLimits& limits) {
    const double accel = limits.maxAccelerationMps2, jerk = limits.maxJerkMps3;
    const double stepJerk = jerk * kStopStepS;
    const Eigen::Vector2d initial = v;
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    std::vector<Setpoint> samples{{0, 0, v.x(), v.y(), a.x(), a.y()}};
    for (int k = 0; k < kLongestStopS / kStopStepS; ++k) {
        const double speed = v.norm();
        // Slowing, and easing the acceleration out now uses up what speed is left.
        const bool easing = a.dot(v) < 0.0 && speed <= a.squaredNorm() / (2.0 * jerk);
        const Eigen::Vector2d wanted =
            easing || speed == 0.0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(-accel * v / speed);
        Eigen::Vector2d change = wanted - a;
        if (change.norm() > stepJerk)
            change *= stepJerk / change.norm();
        a += change;
        p += v * kStopStepS + 0.5 * a * kStopStepS * kStopStepS;
        v += a * kStopStepS;
        const bool reversed = v.dot(initial) <= 0.0;
        const bool done = (easing || speed == 0.0) && a.norm() <= stepJerk;
        if (reversed || done) {
            samples.push_back({p.x(), p.y(), 0, 0, 0, 0});
            break;
        }
        samples.push_back({p.x(), p.y(), v.x(), v.y(), a.x(), a.y()});
    }
    samples.back() = {samples.back().xM, samples.back().yM, 0, 0, 0, 0};
    return samples;
}

}  // namespace

MovePlan::MovePlan(PathPoint from, PathPoint to, double startS, const MoveLimits& limits)
    : base_(from), to_(to), startS_(startS) {
    moves_.emplace_back(PathPoint{0, 0}, PathPoint{to.xM - from.xM, to.yM - from.yM}, startS,
                        limits);
    endS_ = moves_.back().endS();
}

MovePlan MovePlan::fromMotion(const Setpoint& state, PathPoint to, double startS,
                              const MoveLimits& limits) {
    if (auto problem = limits.validate(); !problem.empty())
        throw std::invalid_argument(problem);
    if (!finite(state) || !std::isfinite(to.xM) || !std::isfinite(to.yM) || !std::isfinite(startS))
        throw std::invalid_argument("a move needs a finite state, target and start");
    MovePlan plan;
    plan.base_ = {state.xM, state.yM};
    plan.to_ = to;
    plan.startS_ = plan.stopStartS_ = startS;
    plan.stop_ = stopFrom({state.vxMps, state.vyMps}, {state.axMps2, state.ayMps2}, limits);
    const Setpoint& stopped = plan.stop_.back();
    const double stopEndS = startS + (plan.stop_.size() - 1) * kStopStepS;
    plan.moves_.emplace_back(
        PathPoint{0, 0}, PathPoint{to.xM - state.xM - stopped.xM, to.yM - state.yM - stopped.yM},
        stopEndS, limits);
    plan.endS_ = plan.moves_.back().endS();
    return plan;
}

void MovePlan::retarget(PathPoint to, double nowS, const MoveLimits& limits) {
    std::erase_if(moves_, [&](const PlannedMove& move) {
        if (move.endS() > nowS)
            return false;
        base_.xM += move.to().xM;
        base_.yM += move.to().yM;
        return true;
    });
    if (!stop_.empty() && stopStartS_ + (stop_.size() - 1) * kStopStepS <= nowS) {
        base_.xM += stop_.back().xM;
        base_.yM += stop_.back().yM;
        stop_.clear();
    }
    moves_.emplace_back(PathPoint{0, 0}, PathPoint{to.xM - to_.xM, to.yM - to_.yM}, nowS, limits);
    to_ = to;
    startS_ = nowS;
    endS_ = std::max(endS_, moves_.back().endS());
}

Setpoint MovePlan::at(double timeS) const {
    Setpoint sum{base_.xM, base_.yM};
    if (!stop_.empty()) {
        const double k = std::clamp((timeS - stopStartS_) / kStopStepS, 0.0,
                                    static_cast<double>(stop_.size() - 1));
        const std::size_t i = std::min(static_cast<std::size_t>(k), stop_.size() - 1);
        const std::size_t j = std::min(i + 1, stop_.size() - 1);
        const double f = k - i;
        const Setpoint &a = stop_[i], &b = stop_[j];
        add(sum, {a.xM + f * (b.xM - a.xM), a.yM + f * (b.yM - a.yM),
                  a.vxMps + f * (b.vxMps - a.vxMps), a.vyMps + f * (b.vyMps - a.vyMps),
                  a.axMps2 + f * (b.axMps2 - a.axMps2), a.ayMps2 + f * (b.ayMps2 - a.ayMps2)});
    }
    for (const PlannedMove& move : moves_)
        add(sum, move.at(timeS));
    return sum;
}

}  // namespace ballplate::control
