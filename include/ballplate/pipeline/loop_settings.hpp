#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/pid_gains.hpp"
#include "ballplate/control/sequence.hpp"
#include "ballplate/control/setpoint.hpp"
#include "ballplate/control/trajectory.hpp"
#include "ballplate/kinematics/plate_pose.hpp"
#include "ballplate/vision/ball_detector.hpp"

namespace ballplate::pipeline {

/// Who moves the plate: nobody (held level), the operator's sliders, or the ball controller.
enum class LoopMode { Level, Manual, Balance };

/// Where the ball should go: a fixed point, one of the generated paths, or a drawn polyline.
struct TargetSettings {
    control::Setpoint point;                            ///< used when neither path is set
    std::optional<control::TrajectorySpec> trajectory;  ///< a generated path
    std::vector<control::PathPoint> drawnPath;          ///< followed round and round
    double drawnPathSpeedMps = 0.05;
    /// Targets reached in turn by where the ball is; when set, it drives the setpoint.
    std::vector<control::SequenceTarget> sequence;

    /// The path to draw for people: the drawn one, and the generated one sampled around a lap
    /// (empty for a fixed point).
    std::vector<control::PathPoint> outline() const;

    bool operator==(const TargetSettings&) const = default;
};

/// Everything the operator tunes, copied by the loop once per tick as one value.
struct LoopSettings {
    vision::BallDetectorSettings ball;
    control::ControllerGains gains = control::defaultControllerGains();
    LoopMode mode = LoopMode::Balance;
    kinematics::Tilt manualTilt;  ///< used in Manual mode
    /// The operator's tilt limit (magnitude), inside the rig's reachable set; at most the rig
    /// file's limit (forRig starts there).
    double tiltLimitRad = 0.3490658503988659;  // 20°
    TargetSettings target;
    /// A new setpoint is approached along a planned move (false: the setpoint jumps).
    bool plannedMoves = true;
    /// A generated path's repeating error is learnt lap by lap (control::LapLearner).
    bool learnLaps = false;
    std::array<double, 3> trimUs{0.0, 0.0, 0.0};  ///< added to each servo's pulse
    bool wantMask = false;                        ///< the ball mask costs time; only on request

    /// Empty when the loop can use these settings, otherwise the first problem.
    std::string validate() const;

    /// The defaults for this rig: its own tilt limit.
    static LoopSettings forRig(const config::RigConfig& rig);
};

/// What an operator changed from `before` to `after`, one line each in operator units, for the
/// event log ("x Kp 0.800 → 0.900 deg/cm"). The mode, the manual tilt (a jog) and the target are
/// left out: the loop logs its mode, and jogs and clicks are too many to be news.
std::vector<std::string> settingsChanges(const LoopSettings& before, const LoopSettings& after);

}  // namespace ballplate::pipeline
