#pragma once

#include <optional>

#include "ballplate/control/lap_learner.hpp"
#include "ballplate/control/rounded_loop.hpp"
#include "ballplate/control/sequence.hpp"
#include "ballplate/pipeline/loop_settings.hpp"
#include "ballplate/pipeline/loop_snapshot.hpp"

namespace ballplate::pipeline {

/// Runs the operator's target: a point, a generated path on its own clock, a drawn path
/// followed round and round, or a sequence reached target by target. Says where the ball
/// should be at any moment, never where it would fall off the plate.
class TargetRunner {
  public:
    /// A runner that keeps setpoints within `mostRadiusM` of the plate's centre.
    explicit TargetRunner(double mostRadiusM) : mostRadiusM_(mostRadiusM) {}

    /// Starts `target` at `nowS` (its path clock, sequence and drawn loop) unless it is the one
    /// running already.
    void take(const TargetSettings& target, double nowS);
    /// Forgets the target: the next take() starts it afresh (a new clock).
    void reset() { target_.reset(); }
    /// Whether a path's laps (a generated path's, or a drawn one's of a second or more) are
    /// learnt from now on (off: what was learnt goes).
    void learnLaps(bool on);
    /// Whether a path's laps are being learnt now.
    bool learning() const { return laps_.has_value(); }
    /// A sequence advances by where the ball is, a learnt path learns from it; call it only
    /// while the controller drives the ball.
    void observe(double nowS, const control::BallMeasurement& ball);
    /// The setpoint at `nowS`, kept on the plate. Needs a target taken.
    control::Setpoint at(double nowS) const;
    /// What the loops aim at, at `nowS`: the setpoint and what the path's laps taught.
    control::Setpoint aimAt(double nowS) const;
    /// Writes what runs into `snapshot`: the kind of target, its path, and a sequence's progress.
    void describe(double nowS, LoopSnapshot* snapshot) const;

  private:
    double mostRadiusM_;
    std::optional<TargetSettings> target_;
    std::optional<control::SequenceRunner> sequence_;
    std::optional<control::RoundedLoop> drawnLoop_;  // the drawn path, rounded once
    bool learnLaps_ = false;
    std::optional<control::LapLearner> laps_;  // the path's, while its laps are learnt
    double startS_ = 0.0;
    void startLearning();
    // `sp` moved onto the plate: within mostRadiusM_ of its centre.
    control::Setpoint keptOnPlate(control::Setpoint sp) const;
};

}  // namespace ballplate::pipeline
