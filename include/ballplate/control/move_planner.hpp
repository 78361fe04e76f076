#pragma once

#include <string>
#include <vector>

#include "ballplate/control/setpoint.hpp"
#include "ballplate/control/trajectory.hpp"

namespace ballplate::control {

/// How far a move's tilt may turn over one loop delay unless the gains say otherwise: 6°. A 50 ms
/// camera (80 ms with the actuation) keeps nearly the servos' quarter speed (75 of 88°/s: the step
/// 0.68 s, not 0.67); a 157 ms one is held to 32°/s, where the default gains' planned step
/// overshoots 4–5 % instead of 14 % (docs/control.md).
inline constexpr double kMoveTiltPerLoopDelayRad = 6.0 * 3.14159265358979323846 / 180.0;

/// How much of the tilt limit a planned move's own acceleration takes unless the gains say
/// otherwise: half, the rest left to the feedback loop (MoveLimits::forRig).
inline constexpr double kMoveTiltShare = 0.5;

/// What a planned move may ask of the ball: the acceleration the feedforward tilt gives and how
/// fast that acceleration may change (the plate's tilt rate, through the servos' slew).
struct MoveLimits {
    double maxAccelerationMps2 = 0.8;
    double maxJerkMps3 = 5.0;
    /// How much earlier than the move's position its acceleration is fed forward: the time the
    /// plate takes to reach a commanded tilt (the servos' response), beyond the actuation delay.
    double feedforwardLeadS = 0.015;

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;
    /// How far a setpoint moving steadily at `speedMps` runs on while it stops within these
    /// limits: the acceleration ramps to its limit (or as far as the speed needs) and back.
    double stoppingDistanceM(double speedMps) const;
    /// The limits for a plate that may tilt `feedforwardTiltRad` for the move (the rest of the
    /// tilt budget is left to the feedback loop) and whose tilt changes at most at
    /// `tiltRateRadPerS`.
    static MoveLimits forTilt(double feedforwardTiltRad, double tiltRateRadPerS);
    /// The limits on a rig with `tiltLimitRad` and servos turning at `servoSpeedDegPerS` that
    /// respond in `servoResponseS`: half the tilt for the move's own acceleration (all the
    /// feedforward may take) and a quarter of the servos' speed for how fast it may change (near
    /// level a servo degree tilts this plate about a degree). Faster is not sooner on the twin:
    /// each tilt step flings an off-centre ball outward by the square of the step, which the
    /// controller cancels only as well as its model of the servos' response.
    static MoveLimits forRig(double tiltLimitRad, double servoSpeedDegPerS, double servoResponseS);
    /// These limits for a loop that sees the ball `loopDelayS` after it was where it was and
    /// whose commands act later still (camera latency plus actuation): the move's tilt changes by
    /// at most `tiltPerLoopDelayRad` over one loop delay, since the feedback corrects the move's
    /// errors only that late, and a faster turn past it leaves the ball overshooting the end.
    MoveLimits forLoopDelay(double loopDelayS, double tiltPerLoopDelayRad) const;
    /// These limits (forRig's: kMoveTiltShare of the tilt at half that share of the servos'
    /// speed) bolder or gentler: `tiltShare` of the tilt at half `tiltShare` of the servos'
    /// speed, the lead kept. A share that is not in (0, 1) keeps them as they are.
    MoveLimits withTiltShare(double tiltShare) const;
};

/// A straight move of the setpoint from one point to another, along a jerk-limited bang-bang
/// profile: the acceleration ramps to its limit, holds, ramps through zero to the opposite
/// limit, holds and ramps back, so the ball starts and stops at rest in close to the least time
/// the limits allow. The setpoint carries the profile's velocity and acceleration, for the
/// controller to feed forward.
class PlannedMove {
  public:
    /// A move from `from` to `to` starting at `startS`; throws std::invalid_argument if the
    /// limits are invalid or a point is not finite.
    PlannedMove(PathPoint from, PathPoint to, double startS, const MoveLimits& limits);

    /// The setpoint at `timeS`: `from` before the start, `to` after the end.
    Setpoint at(double timeS) const;
    double startS() const { return startS_; }
    double durationS() const { return durationS_; }
    double endS() const { return startS_ + durationS_; }
    const PathPoint& to() const { return to_; }

  private:
    struct Segment {
        double durationS;
        double jerkMps3;
    };
    PathPoint from_;
    PathPoint to_;
    double startS_;
    double lengthM_;
    std::vector<Segment> segments_;
    double durationS_ = 0.0;
};

}  // namespace ballplate::control
