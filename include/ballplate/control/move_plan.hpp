#pragma once

#include <vector>

#include "ballplate/control/move_planner.hpp"

namespace ballplate::control {

/// The setpoint's way to a fixed target, re-planned from where it is going rather than from
/// rest: a new target adds a rest-to-rest move of the step it adds, from the moment it came, to
/// the moves already under way, so the setpoint keeps the speed it had (a quick succession of
/// clicks, a program's points). A setpoint moving with no plan behind it (a stream that
/// stopped) first stops within the move limits, then moves back to the target.
class MovePlan {
  public:
    /// A move from rest at `from` to `to`, starting at `startS`; throws std::invalid_argument as
    /// PlannedMove does.
    MovePlan(PathPoint from, PathPoint to, double startS, const MoveLimits& limits);
    /// From `state` (a position with its velocity and acceleration) to rest at `to`: a stop
    /// along the limits, then a move to `to`. Throws std::invalid_argument for a state or point
    /// that is not finite or invalid limits.
    static MovePlan fromMotion(const Setpoint& state, PathPoint to, double startS,
                               const MoveLimits& limits);

    /// Heads for `to` from `nowS` on, keeping the motion under way: adds the move of the step
    /// from the last target to `to`. Moves finished by `nowS` are folded into the base.
    void retarget(PathPoint to, double nowS, const MoveLimits& limits);

    /// The setpoint at `timeS` (its position, velocity and acceleration).
    Setpoint at(double timeS) const;
    /// The target the plan ends at, at rest.
    const PathPoint& to() const { return to_; }
    /// When the latest target was taken up.
    double startS() const { return startS_; }
    /// When the setpoint comes to rest at the target.
    double endS() const { return endS_; }
    /// From the latest target's start to the end.
    double durationS() const { return endS_ - startS_; }

  private:
    MovePlan() = default;
    PathPoint base_;  // where the finished parts have left the setpoint
    PathPoint to_;
    double startS_ = 0.0;
    double endS_ = 0.0;
    // Each move adds its displacement to the base, from zero at its start.
    std::vector<PlannedMove> moves_;
    // A stop from motion, sampled: offsets from the base, from startS_ every kStopStepS.
    std::vector<Setpoint> stop_;
    double stopStartS_ = 0.0;
};

}  // namespace ballplate::control
