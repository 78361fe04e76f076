#pragma once

#include <optional>

#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/scenario.hpp"

namespace ballplate::twin {

/// Settling band: the ball counts as settled within ±5 mm of the final setpoint.
inline constexpr double kSettlingBandM = 0.005;

/// How well one run went. Empty optionals mean "does not apply" (no step, not settled, …).
struct RunMetrics {
    std::optional<double> settlingS;     ///< last time outside the band, after the last event
    std::optional<double> overshootPct;  ///< past the setpoint along the step, % of the step
    std::optional<double> rmsMm;    ///< hold: last half after the last event; path: after lap 1
    std::optional<double> worstMm;  ///< the largest error over the same span
    double maxTiltDeg = 0.0;        ///< largest commanded tilt from level
    bool fell = false;
    std::optional<double> fellAtS;
};

/// Computes the metrics of `run` of `scenario`.
RunMetrics computeMetrics(const SimRun& run, const Scenario& scenario);

/// The RMS distance of the ball from `spec` at the same instant, from `fromS` on (metres): how
/// well a path was followed whatever form it was given in (a path, or points along it).
double rmsFromPathM(const SimRun& run, const control::TrajectorySpec& spec, double fromS);

/// A periodic path's error from `fromS` on, split into what comes back at the same point of every
/// lap and what varies from lap to lap (RMS, metres): what lap learning can take and what it
/// cannot. The repeating part is the mean error at each of `bins` points of the lap, less what
/// the varying part leaves in those means over the laps seen.
struct LapErrorSplit {
    double repeatingM = 0.0;
    double varyingM = 0.0;
    int laps = 0;  ///< whole laps from `fromS` on
};

/// Splits the error of `run` along `spec` (its period the lap) from `fromS` on.
LapErrorSplit splitLapError(const SimRun& run, const control::TrajectorySpec& spec, double fromS,
                            int bins = 200);

}  // namespace ballplate::twin
