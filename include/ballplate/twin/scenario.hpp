#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "ballplate/control/sequence.hpp"
#include "ballplate/control/setpoint.hpp"
#include "ballplate/control/trajectory.hpp"
#include "ballplate/twin/ball_physics.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::config {
class JsonFields;
}

namespace ballplate::twin {

/// The scenario file's schema version this build writes; it reads 1 too (no sequences, paths
/// without an end).
inline constexpr int kScenarioSchemaVersion = 2;

/// From `timeS` on, the ball should hold (xM, yM).
struct SetpointChange {
    double timeS = 0.0;
    double xM = 0.0;
    double yM = 0.0;
};

/// A velocity impulse given to the ball at `timeS`.
struct Push {
    double timeS = 0.0;
    double dvxMps = 0.0;
    double dvyMps = 0.0;
};

/// A path the setpoint follows from `startS` on.
struct ScheduledTrajectory {
    control::TrajectorySpec spec;
    double startS = 0.0;
    std::optional<double> endS;  ///< from "laps" or "end_s": the path's end point is held after
};

/// One closed-loop experiment on the twin: where the ball starts, what it should do, what
/// disturbs it, and how the twin differs from its defaults. Same seed, same result.
struct Scenario {
    std::string name;
    double durationS = 0.0;
    std::uint64_t seed = 1;
    BallState initialBall;
    std::vector<SetpointChange> setpoints;  ///< sorted by time; the first is at t = 0
    std::optional<ScheduledTrajectory> trajectory;
    std::vector<Push> pushes;  ///< sorted by time
    /// Targets reached in turn from t = 0, by where the ball is (instead of setpoints and path).
    std::vector<control::SequenceTarget> sequence;
    TwinParams twin;
    bool renderedCamera =
        false;  ///< "sensor": "rendered": sense through rendered frames and vision
    /// "moves": "planned" (the default): each setpoint change is a planned move from the
    /// previous target; "step": the setpoint jumps.
    bool plannedMoves = true;
    /// "learn_laps": true: the path's repeating error is learnt lap by lap (control::LapLearner).
    bool learnLaps = false;

    /// The setpoint in force at `timeS`.
    control::Setpoint setpointAt(double timeS) const;
    /// The time of the last setpoint change or push (0 if none after the start).
    double lastEventS() const;
};

/// One sequence target from its JSON ({"x_m", "y_m"} or {"path": {…}, "laps"}, with optional
/// "tolerance_m", "dwell_s", "timeout_s"); throws config::ConfigError naming the field.
control::SequenceTarget parseSequenceTarget(const config::JsonFields& item);
/// The JSON parseSequenceTarget reads.
nlohmann::json sequenceTargetJson(const control::SequenceTarget& target);

/// Parses scenario JSON from `sourceName`; throws config::ConfigError naming the field.
Scenario parseScenario(const nlohmann::json& json, const std::string& sourceName);
/// Reads a scenario file.
Scenario loadScenarioFile(const std::string& path);
/// A scenario shipped with the program ("step", "push", "circle", "fast-circle", "figure8",
/// "hold", "sequence"); throws
/// config::ConfigError listing the names if `name` is not one of them.
Scenario builtinScenario(const std::string& name);
/// The names builtinScenario accepts.
std::vector<std::string> builtinScenarioNames();
/// `spec` as fixed setpoints every `everyS` over `durationS`, each the path's point at its
/// time: the path as a program outside would stream it.
std::vector<SetpointChange> setpointsAlong(const control::TrajectorySpec& spec, double everyS,
                                           double durationS);
/// A file path if `nameOrPath` names an existing file, otherwise a built-in scenario.
Scenario resolveScenario(const std::string& nameOrPath);

}  // namespace ballplate::twin
