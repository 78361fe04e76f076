#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/control/pid_gains.hpp"
#include "ballplate/twin/scenario.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::tuning {

/// The step an operator makes: the ball held 10 cm out for `heldS` (3 s, as the "held-step"
/// scenario), then a click moves the target to the centre `framePhase` (0..1) of a camera frame
/// after a frame. The loop reads its schedule `leadS` ahead (its prediction), so the schedule
/// changes that much after the click, and the loop sees the click only from then on. `afterS`:
/// run on that long.
twin::Scenario clickedStepTest(const twin::TwinParams& twin, std::uint64_t seed, double framePhase,
                               double leadS, double afterS = 8.0, double heldS = 3.0);

/// How one controller does on clicked steps, settling counted from the click.
struct ClickedStep {
    std::optional<double> settlingS;         ///< the worst run's last time outside 5 mm
    std::optional<double> typicalSettlingS;  ///< the median run's
    std::optional<double> meanSettlingS;     ///< over the runs
    double overshootPct = 0.0;               ///< the worst run's, % of the step
    double meanOvershootPct = 0.0;
    bool fell = false;  ///< the ball left the plate in any run
};

/// Clicked steps on each of `seeds`, `phasesPerSeed` clicks a frame apart by as many parts of
/// it; with one, the phase turns a quarter frame from seed to seed, so twelve seeds see four.
/// A run that never settles leaves the settling figures empty. `afterS`, `heldS`: as
/// clickedStepTest's.
ClickedStep measureClickedStep(const config::RigConfig& rig, const twin::TwinParams& twin,
                               const control::ControllerGains& gains,
                               const std::vector<std::uint64_t>& seeds, int phasesPerSeed = 1,
                               double afterS = 8.0, double heldS = 3.0);

}  // namespace ballplate::tuning
