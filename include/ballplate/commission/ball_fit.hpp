#pragma once

#include <functional>
#include <vector>

#include "ballplate/commission/plate_probe.hpp"
#include "ballplate/common/result.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::commission {

/// How the ball rolls on this plate: p̈ = fraction·(gravity along the plate) − damping·ṗ.
struct BallRoll {
    double rollingFraction = 0.0;  ///< 3/5 for a hollow ball, 5/7 for a solid one
    double dampingPerS = 0.0;
    double residualM = 0.0;  ///< RMS of the fitted paths against the seen ones
    int rolls = 0;           ///< rolls the fit rests on
    int frames = 0;          ///< frames the fit rests on
};

/// One roll: the plate tilts `tiltDeg` about x (`aboutX`) or y one way for a phase, twice as
/// long the other way, and back for a phase, so the ball rolls out and returns.
struct RollPlan {
    bool aboutX = false;
    double tiltDeg = 5.0;
    double phaseS = 0.4;
};

/// The rolls commissioning makes: both axes, two tilts each, so that the camera's tilt errors,
/// which differ from pose to pose, average out.
std::vector<RollPlan> defaultRolls();

/// With the ball at rest near the centre (`recentre` is asked to put it there when it is not,
/// and returns false if nobody can), rolls it as `rolls` say, reading the plate's tilt and the
/// ball frame by frame, and fits one rolling fraction and damping to every roll's path under
/// the measured tilt. Fails when the ball is not near the centre or is lost on the way.
Result<BallRoll> fitBallRoll(PlateProbe& probe, const config::RigConfig& rig,
                             const std::function<bool()>& recentre,
                             const std::vector<RollPlan>& rolls = defaultRolls());

/// A damping found (by a fit, or a twin's), as the rig file keeps it (0..5 /s).
double rigFileDampingPerS(double dampingPerS);

/// `rig` with the rolling damping of `twin`'s ball, as its ball step writes it: for benches
/// and tests of drawn rigs that were never rolled on.
config::RigConfig withRollingDampingOf(const config::RigConfig& rig, const twin::TwinParams& twin);

}  // namespace ballplate::commission
