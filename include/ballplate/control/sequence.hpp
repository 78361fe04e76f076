#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ballplate/control/setpoint.hpp"
#include "ballplate/control/trajectory.hpp"

namespace ballplate::control {

/// One step of a task: a point to reach and stay at, or a path to follow for some laps.
struct SequenceTarget {
    PathPoint point;                     ///< the point (unused for a path)
    std::optional<TrajectorySpec> path;  ///< a path instead of a point
    int laps = 1;                        ///< a path's laps; it is done after them
    double toleranceM = 0.015;           ///< a point is reached within this distance
    double dwellS = 2.0;                 ///< … and done after staying that close this long
    double timeoutS = 10.0;              ///< given up (a failure) after this long

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;

    bool operator==(const SequenceTarget&) const = default;
};

/// How one target went.
struct TargetRecord {
    double startS = 0.0;             ///< when it became the target
    std::optional<double> enteredS;  ///< when the ball came within tolerance for the last time
    std::optional<double> doneS;     ///< when it was done (dwell held, or the laps run)
    bool timedOut = false;
};

/// Runs a sequence of targets by where the ball is, not by the clock: the next target starts
/// once the ball has stayed within a point's tolerance for its dwell (leaving restarts the
/// dwell), or a path's laps are run, or after the target's time-out, which counts as a failure.
class SequenceRunner {
  public:
    /// A runner starting at `startS`; throws std::invalid_argument if a target is invalid.
    SequenceRunner(std::vector<SequenceTarget> targets, double startS);

    /// Advances by a new ball measurement at `nowS` (an unseen ball never counts as inside).
    void observe(double nowS, const BallMeasurement& ball);
    /// The setpoint the current target asks for at `timeS` (the last target's once finished).
    Setpoint setpointAt(double timeS) const;
    bool finished() const { return current_ >= targets_.size(); }
    /// Whether every target was done in time (so far).
    bool succeeded() const;
    const std::vector<TargetRecord>& records() const { return records_; }
    std::size_t currentIndex() const { return current_; }
    const std::vector<SequenceTarget>& targets() const { return targets_; }

  private:
    void advance(double nowS);

    std::vector<SequenceTarget> targets_;
    std::vector<TargetRecord> records_;
    std::size_t current_ = 0;
    bool inside_ = false;
};

}  // namespace ballplate::control
