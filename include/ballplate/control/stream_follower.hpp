#pragma once

#include <optional>

#include "ballplate/control/move_plan.hpp"
#include "ballplate/control/move_planner.hpp"
#include "ballplate/control/setpoint.hpp"
#include "ballplate/control/setpoint_stream.hpp"

namespace ballplate::control {

/// Fixed setpoints followed as a stream: the path through its points on time along a turn, behind
/// a line by what stopping at its last point takes, and stopping toward that point once the next
/// is overdue, since a stream ends without warning.
class StreamFollower {
  public:
    /// The loop at this step: the time between its frames, and the move limits as gently as its
    /// delay asks.
    struct Loop {
        double frameS = 1.0 / 30.0;
        MoveLimits limits;
    };

    /// Notes `point`, meant for `aimS`; returns whether the points flow as a stream. `planned`
    /// is the move the points before the stream was recognised were planned as, if any.
    bool note(PathPoint point, double aimS, const Loop& loop,
              const std::optional<MovePlan>& planned);
    /// Whether the stream flowed at the latest point noted.
    bool following() const { return following_; }
    /// The setpoint at `timeS`, allowing for the frames the points are seen at.
    Setpoint at(double timeS, const Loop& loop) const;
    /// The stop toward the last point begun when the next one was overdue, if it was begun for
    /// the stream as it stands: a stream that stopped carries on with it as a move.
    std::optional<MovePlan> stopUnderWay() const;
    /// Forgets the stream.
    void clear();

  private:
    SetpointStream stream_;
    bool following_ = false;
    // While the stream's next point is late: the setpoint slowing toward its last point.
    mutable std::optional<MovePlan> overdue_;
    mutable double overdueFromS_ = 0.0;
    // How far behind a straight stream the setpoint keeps, so it can stop at the latest point
    // should no other come; and when that was last brought up to date.
    double brakeLagS_ = 0.0;
    double brakeLagAtS_ = 0.0;

    // How late the points are seen, on average, through the loop's frames.
    double lateS(const Loop& loop) const;
    bool overdueAt(double timeS, const Loop& loop) const;
    const MovePlan& overdueStop(const Loop& loop) const;
    // The brake lag the stream's speed and straightness ask for.
    double wantedBrakeLagS(const Loop& loop) const;
    // The brake lag of a stream just recognised at `aimS`, and its update at each later point.
    void startBrakeLag(double aimS, const Loop& loop, const std::optional<MovePlan>& planned);
    void updateBrakeLag(double aimS, const Loop& loop);
};

}  // namespace ballplate::control
