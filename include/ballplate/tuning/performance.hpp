#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/pid_gains.hpp"
#include "ballplate/twin/scenario.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::tuning {

/// How one controller does on one twin in the three tests a tuning is judged by.
struct Performance {
    std::optional<double> stepSettlingS;     ///< 10 cm step: last time outside 5 mm
    std::optional<double> stepOvershootPct;  ///< past the setpoint, % of the step
    std::optional<double> pushSettlingS;     ///< after a 0.22 m/s push at the centre
    std::optional<double> holdRmsMm;         ///< holding still, second half of the run
    double maxTiltDeg = 0.0;                 ///< steepest command in any of the runs
    bool fell = false;                       ///< the ball left the plate in any run
};

/// Which of the three tests to run.
struct Tests {
    bool step = true;
    bool push = true;
    bool hold = true;
};

/// The 10 cm step (ball at x = 10 cm, setpoint the centre) on `twin`, long enough to settle in
/// `durationS`.
twin::Scenario stepTest(const twin::TwinParams& twin, std::uint64_t seed, double durationS = 8.0);
/// The push test: the ball at rest on the centre gets (0.20, −0.10) m/s at 1 s.
twin::Scenario pushTest(const twin::TwinParams& twin, std::uint64_t seed);
/// The hold test: the ball held at (3, −2) cm for 10 s.
twin::Scenario holdTest(const twin::TwinParams& twin, std::uint64_t seed);

/// The figures of several noise seeds as one: the step by its worst seed (a limit must hold on
/// every seed), push and hold by their mean (figures to compare), fell if any seed fell.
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
