#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/pid_gains.hpp"
#include "ballplate/twin/scenario.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::tuning {

/// How one controller does on one twin in the tests a tuning is judged by.
struct Performance {
    std::optional<double> stepSettlingS;          ///< 10 cm planned step: last time outside 5 mm
    std::optional<double> stepOvershootPct;       ///< past the setpoint, % of the step
    std::optional<double> plainStepSettlingS;     ///< the same step given at once, not planned
    std::optional<double> plainStepOvershootPct;  ///< its overshoot
    /// Over several seeds the steps count by their worst seed; these are their median seed
    /// (the step an operator typically sees). One seed: the same as the above.
    std::optional<double> typicalStepSettlingS;
    std::optional<double> typicalPlainStepSettlingS;
    /// The steps' median overshoot over the seeds: whether gains typically keep a step within a
    /// request, a judgement the number of seeds does not sway as the worst seed's does.
    std::optional<double> typicalStepOvershootPct;
    std::optional<double> typicalPlainStepOvershootPct;
    std::optional<double> pushSettlingS;  ///< after a 0.22 m/s push at the centre
    std::optional<double> holdRmsMm;      ///< holding still, second half of the run
    bool pathsRan = false;    ///< the circle and the sequence were run (they count for `fell`)
    double maxTiltDeg = 0.0;  ///< steepest command in any of the runs, from level
    bool fell = false;        ///< the ball left the plate in any run
};

/// Which tests to run.
struct Tests {
    bool step = true;  ///< the planned 10 cm step (the mode the window and sim default to)
    bool push = true;
    bool hold = true;
    bool plainStep = false;  ///< the same step, unplanned
    bool paths = false;      ///< the shipped circle and sequence, for a dropped ball only

    /// Every test.
    static Tests all() { return {true, true, true, true, true}; }
};

/// The 10 cm step (ball at x = 10 cm, setpoint the centre) on `twin`, long enough to settle in
/// `durationS`; a planned move unless `planned` is false.
twin::Scenario stepTest(const twin::TwinParams& twin, std::uint64_t seed, double durationS = 8.0,
                        bool planned = true);
/// The push test: the ball at rest on the centre gets (0.20, −0.10) m/s at 1 s.
twin::Scenario pushTest(const twin::TwinParams& twin, std::uint64_t seed);
/// The hold test: the ball held at (3, −2) cm for 10 s.
twin::Scenario holdTest(const twin::TwinParams& twin, std::uint64_t seed);

/// The figures of several noise seeds as one: the steps by their worst seed (a limit must hold on
/// every seed) and their median, push and hold by their mean (figures to compare), fell if any
/// seed fell.
Performance acrossSeeds(const std::vector<Performance>& perSeed);

/// Runs the chosen tests of `gains` on the twin `twin` of `rig` (model sensor).
Performance measurePerformance(const config::RigConfig& rig, const twin::TwinParams& twin,
                               const control::ControllerGains& gains, std::uint64_t seed,
                               const Tests& tests = {}, double stepDurationS = 8.0);
/// measurePerformance on each of `seeds`, combined by acrossSeeds.
Performance measureOverSeeds(const config::RigConfig& rig, const twin::TwinParams& twin,
                             const control::ControllerGains& gains,
                             const std::vector<std::uint64_t>& seeds, const Tests& tests = {},
                             double stepDurationS = 8.0);

}  // namespace ballplate::tuning
