#pragma once

namespace ballplate::control {

/// Whether the ball is being held at a point: the setpoint at rest and the ball within a
/// band of it for a while. A push, a new target or a path ends the hold at once.
class HoldWatch {
  public:
    /// The ball counts as held once within `bandM` of a setpoint at rest for `forS`.
    HoldWatch(double bandM, double forS);

    /// Notes one step at `timeS`: whether the setpoint is a point at rest and how far the
    /// ball is from it. Returns whether the ball is held now.
    bool note(bool setpointAtRest, double errorM, double timeS);
    /// Forgets the hold (the next step starts counting afresh).
    void reset() {
        since_ = false;
        held_ = false;
    }
    bool held() const { return held_; }

  private:
    double bandM_;
    double forS_;
    bool since_ = false;  // a start time is counting
    double sinceS_ = 0.0;
    bool held_ = false;
};

}  // namespace ballplate::control
