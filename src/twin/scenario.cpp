#include "ballplate/twin/scenario.hpp"

#include <algorithm>
#include <fstream>
#include <map>

#include "ballplate/config/json_fields.hpp"
#include "ballplate/config/schema_upgrade.hpp"

namespace ballplate::twin {
namespace {

// Shipped scenarios, written in the same format users write, and parsed by the same code.
const std::map<std::string, const char*>& builtins() {
    static const std::map<std::string, const char*> table = {
        {"step", R"({"schema_version": 2, "name": "step", "duration_s": 8,
                     "ball": {"x_m": 0.10, "y_m": 0.0},
                     "setpoints": [{"t_s": 0, "x_m": 0.0, "y_m": 0.0}]})"},
        // The operator's step: the ball held 10 cm out until the plate has learnt its offset,
        // then the setpoint jumps to the centre (the step above starts the controller too).
        {"held-step", R"({"schema_version": 2, "name": "held-step", "duration_s": 11,
                          "ball": {"x_m": 0.10, "y_m": 0.0},
                          "setpoints": [{"t_s": 0, "x_m": 0.10, "y_m": 0.0},
                                        {"t_s": 3, "x_m": 0.0, "y_m": 0.0}]})"},
        {"push", R"({"schema_version": 2, "name": "push", "duration_s": 8,
                     "pushes": [{"t_s": 1.0, "vx_mps": 0.20, "vy_mps": -0.10}]})"},
        {"circle", R"({"schema_version": 2, "name": "circle", "duration_s": 18,
                       "ball": {"x_m": 0.05, "y_m": 0.0},
                       "trajectory": {"kind": "circle", "radius_m": 0.05, "period_s": 6,
                                      "start_s": 0}})"},
        {"figure8", R"({"schema_version": 2, "name": "figure8", "duration_s": 24,
                        "trajectory": {"kind": "figure8", "radius_m": 0.07, "period_s": 8,
                                       "start_s": 0}})"},
        {"fast-circle", R"({"schema_version": 2, "name": "fast-circle", "duration_s": 16,
                            "ball": {"x_m": 0.08, "y_m": 0.0},
                            "trajectory": {"kind": "circle", "radius_m": 0.08, "period_s": 4,
                                           "start_s": 0}})"},
        {"sequence", R"({"schema_version": 2, "name": "sequence", "duration_s": 14,
                         "sequence": [
                           {"x_m": 0.08, "y_m": 0.0, "tolerance_m": 0.015, "dwell_s": 2,
                            "timeout_s": 5},
                           {"x_m": -0.04, "y_m": 0.06, "tolerance_m": 0.015, "dwell_s": 2,
                            "timeout_s": 5},
                           {"x_m": -0.04, "y_m": -0.08, "tolerance_m": 0.015, "dwell_s": 2,
                            "timeout_s": 5},
                           {"x_m": 0.06, "y_m": 0.0, "tolerance_m": 0.015, "dwell_s": 2,
                            "timeout_s": 5}]})"},
        {"hold", R"({"schema_version": 2, "name": "hold", "duration_s": 10,
                     "setpoints": [{"t_s": 0, "x_m": 0.03, "y_m": -0.02}],
                     "ball": {"x_m": 0.03, "y_m": -0.02}})"},
    };
    return table;
}

// A scenario lasts at most 600 s; nothing in it happens outside that.
double nonNegativeTime(const config::JsonFields& fields, const std::string& key) {
    return fields.numberIn(key, 0.0, 600.0, "s");
}

// Positions on a plate (the largest a rig file allows is 0.5 m across the radius) and the
// speeds a flick gives a ball.
constexpr double kMostPlateM = 0.5;
constexpr double kMostBallMps = 5.0;

template <typename T>
void sortByTime(std::vector<T>& items) {
    std::stable_sort(items.begin(), items.end(),
                     [](const T& a, const T& b) { return a.timeS < b.timeS; });
}

control::TrajectorySpec parsePath(const config::JsonFields& t) {
    control::TrajectorySpec spec;
    try {
        spec.kind = control::trajectoryKindFromName(t.text("kind"));
    } catch (const std::invalid_argument& e) {
        t.fail("kind", e.what());
    }
    spec.radiusM = t.positive("radius_m");
    spec.periodS = t.positive("period_s");
    spec.centreXM = t.numberOr("centre_x_m", 0.0);
    spec.centreYM = t.numberOr("centre_y_m", 0.0);
    if (auto problem = spec.validate(); !problem.empty())
        t.fail("", problem);
    return spec;
}

}  // namespace

control::SequenceTarget parseSequenceTarget(const config::JsonFields& item) {
    control::SequenceTarget target;
    if (item.has("path")) {
        const auto path = item.object("path");
        target.path = parsePath(path);
        path.rejectUnknownKeys();
        target.laps = item.integerOr("laps", 1);
    } else {
        target.point = {item.number("x_m"), item.number("y_m")};
    }
    target.toleranceM = item.numberOr("tolerance_m", target.toleranceM);
    target.dwellS = item.numberOr("dwell_s", target.dwellS);
    target.timeoutS = item.numberOr("timeout_s", target.timeoutS);
    if (auto problem = target.validate(); !problem.empty())
        item.fail("", problem);
    item.rejectUnknownKeys();
    return target;
}

nlohmann::json sequenceTargetJson(const control::SequenceTarget& t) {
    nlohmann::json j = {
        {"tolerance_m", t.toleranceM}, {"dwell_s", t.dwellS}, {"timeout_s", t.timeoutS}};
    if (t.path) {
        j["path"] = {{"kind", control::trajectoryKindName(t.path->kind)},
                     {"radius_m", t.path->radiusM},
                     {"period_s", t.path->periodS},
                     {"centre_x_m", t.path->centreXM},
                     {"centre_y_m", t.path->centreYM}};
        j["laps"] = t.laps;
    } else {
        j["x_m"] = t.point.xM;
        j["y_m"] = t.point.yM;
    }
    return j;
}

control::Setpoint Scenario::setpointAt(double timeS) const {
    if (trajectory && timeS >= trajectory->startS) {
        if (trajectory->endS && timeS >= *trajectory->endS) {
            const control::Setpoint end = control::trajectorySetpoint(
                trajectory->spec, *trajectory->endS - trajectory->startS);
            return {end.xM, end.yM};
        }
        return control::trajectorySetpoint(trajectory->spec, timeS - trajectory->startS);
    }
    control::Setpoint setpoint;
    for (const auto& change : setpoints) {
        if (change.timeS > timeS)
            break;
        setpoint.xM = change.xM;
        setpoint.yM = change.yM;
    }
    return setpoint;
}

double Scenario::lastEventS() const {
    double last = 0.0;
    for (const auto& change : setpoints)
        last = std::max(last, change.timeS);
    for (const auto& push : pushes)
        last = std::max(last, push.timeS);
    return last;
}

Scenario parseScenario(const nlohmann::json& original, const std::string& sourceName) {
    nlohmann::json json = original;
    // Version 2 only added fields: a version 1 file reads as it is.
    const int version = config::upgradeSchema(
        json, "scenario", sourceName, kScenarioSchemaVersion,
        {{1, "sequences, path laps and end times are new; nothing else changed", {}}});
    const config::JsonFields root(json, sourceName);
    (void)root.integer("schema_version");  // checked above
    auto needsVersion2 = [&](const config::JsonFields& fields, const std::string& key) {
        if (version < 2)
            fields.fail(key, "needs schema_version 2");
    };
    Scenario s;
    s.name = root.textOr("name", sourceName);
    s.durationS = root.positive("duration_s");
    if (s.durationS > 600.0)
        root.fail("duration_s", "must be at most 600 s");
    const int seed = root.integerOr("seed", 1);
    if (seed < 0)
        root.fail("seed", "must be >= 0");
    s.seed = static_cast<std::uint64_t>(seed);

    if (root.has("ball")) {
        const auto ball = root.object("ball");
        s.initialBall = {ball.numberInOr("x_m", 0.0, -kMostPlateM, kMostPlateM, "m"),
                         ball.numberInOr("y_m", 0.0, -kMostPlateM, kMostPlateM, "m"),
                         ball.numberInOr("vx_mps", 0.0, -kMostBallMps, kMostBallMps, "m/s"),
                         ball.numberInOr("vy_mps", 0.0, -kMostBallMps, kMostBallMps, "m/s")};
        ball.rejectUnknownKeys();
    }
    for (const auto& item : root.objectsOr("setpoints")) {
        SetpointChange change{nonNegativeTime(item, "t_s"),
                              item.numberIn("x_m", -kMostPlateM, kMostPlateM, "m"),
                              item.numberIn("y_m", -kMostPlateM, kMostPlateM, "m")};
        item.rejectUnknownKeys();
        s.setpoints.push_back(change);
    }
    sortByTime(s.setpoints);
    if (s.setpoints.empty() || s.setpoints.front().timeS > 0.0) {
        s.setpoints.insert(s.setpoints.begin(), SetpointChange{});
    }
    if (root.has("trajectory")) {
        const auto t = root.object("trajectory");
        ScheduledTrajectory scheduled;
        scheduled.spec = parsePath(t);
        scheduled.startS = t.has("start_s") ? nonNegativeTime(t, "start_s") : 0.0;
        if (t.has("laps")) {
            needsVersion2(t, "laps");
            const int laps = t.integer("laps");
            if (laps < 1)
                t.fail("laps", "must be at least 1");
            scheduled.endS = scheduled.startS + laps * scheduled.spec.periodS;
        }
        if (t.has("end_s")) {
            needsVersion2(t, "end_s");
            if (scheduled.endS)
                t.fail("end_s", "give laps or end_s, not both");
            scheduled.endS = t.number("end_s");
            if (*scheduled.endS <= scheduled.startS)
                t.fail("end_s", "must be after start_s");
        }
        t.rejectUnknownKeys();
        s.trajectory = scheduled;
    }
    for (const auto& item : root.objectsOr("pushes")) {
        s.pushes.push_back({nonNegativeTime(item, "t_s"),
                            item.numberIn("vx_mps", -kMostBallMps, kMostBallMps, "m/s"),
                            item.numberIn("vy_mps", -kMostBallMps, kMostBallMps, "m/s")});
        item.rejectUnknownKeys();
    }
    sortByTime(s.pushes);
    for (const auto& item : root.objectsOr("sequence")) {
        needsVersion2(root, "sequence");
        s.sequence.push_back(parseSequenceTarget(item));
    }
    if (!s.sequence.empty() && s.trajectory)
        root.fail("sequence", "a scenario has a sequence or a trajectory, not both");
    if (root.has("twin"))
        applyTwinOverrides(root.object("twin"), s.twin);
    const std::string sensor = root.textOr("sensor", "model");
    if (sensor != "model" && sensor != "rendered") {
        root.fail("sensor", "must be \"model\" or \"rendered\"");
    }
    s.renderedCamera = sensor == "rendered";
    const std::string moves = root.textOr("moves", "planned");
    if (moves != "planned" && moves != "step")
        root.fail("moves", "must be \"planned\" or \"step\"");
    s.plannedMoves = moves == "planned";
    s.learnLaps = root.booleanOr("learn_laps", false);
    if (s.learnLaps && !s.trajectory)
        root.fail("learn_laps", "learns the laps of a trajectory: this scenario has none");
    // Bound a run's work, whatever mix of duration and step asks for it (about a minute).
    constexpr double kMaxPhysicsSteps = 2.4e6;
    if (s.durationS / s.twin.physicsStepS > kMaxPhysicsSteps) {
        root.fail("duration_s", "with physics_step_s " + std::to_string(s.twin.physicsStepS) +
                                    " s this run needs more than 2.4 million physics steps");
    }
    root.rejectUnknownKeys();
    return s;
}

Scenario loadScenarioFile(const std::string& path) {
    return parseScenario(config::readJsonFile(path), path);
}

Scenario builtinScenario(const std::string& name) {
    const auto it = builtins().find(name);
    if (it == builtins().end()) {
        std::string names;
        for (const auto& n : builtinScenarioNames())
            names += (names.empty() ? "" : ", ") + n;
        throw config::ConfigError("no scenario file or built-in scenario named '" + name +
                                  "' (built-in: " + names + ")");
    }
    return parseScenario(config::parseJsonText(it->second, "built-in " + name), name);
}

std::vector<SetpointChange> setpointsAlong(const control::TrajectorySpec& spec, double everyS,
                                           double durationS) {
    std::vector<SetpointChange> points;
    for (int k = 0; k * everyS < durationS; ++k) {
        const control::Setpoint p = control::trajectorySetpoint(spec, k * everyS);
        points.push_back({k * everyS, p.xM, p.yM});
    }
    return points;
}

std::vector<std::string> builtinScenarioNames() {
    std::vector<std::string> names;
    for (const auto& entry : builtins())
        names.push_back(entry.first);
    return names;
}

Scenario resolveScenario(const std::string& nameOrPath) {
    if (std::ifstream(nameOrPath).good())
        return loadScenarioFile(nameOrPath);
    return builtinScenario(nameOrPath);
}

}  // namespace ballplate::twin
