#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/tuning/performance.hpp"
#include "ballplate/tuning/second_order_design.hpp"
#include "ballplate/twin/twin_params.hpp"

namespace ballplate::tuning {

/// What the operator asks of the 10 cm step.
struct TuneRequest {
    std::optional<double> settlingS;  ///< none: as fast as the rig allows
    double overshootPct = 5.0;
    /// The gains in use: among designs that meet the request, one at least as good as these on
    /// the step, the push and the hold is preferred.
    control::ControllerGains current = control::defaultControllerGains();
    /// Threads the twin runs may use (0: one per core); the window leaves the loop a core.
    unsigned threads = 0;

    /// Empty when usable, otherwise what is wrong.
    std::string validate() const;
};

/// One design the search tried, with its step on the twin.
struct Candidate {
    SecondOrderDesign design;  ///< the pole placement the gains come from
    control::ControllerGains gains;
    Performance performance;  ///< the step only, unless the candidate was shortlisted
    bool inUse = false;       ///< these are the gains in use, not a design (`design` is unset)
    bool designed = true;     ///< the gains come from `design` (not the gains in use, moved)
};

/// The outcome of a tuning: the chosen settings or a refusal, and the figures behind either.
struct TuneResult {
    bool met = false;             ///< the request can be met; the chosen gains meet it
    std::string refusal;          ///< why not, with the fastest figures the rig reaches
    Candidate chosen;             ///< met: the gains to apply; refused: the fastest design found
    SecondOrderDesign analytic;   ///< what pole placement alone gives for the request
    Performance predicted;        ///< the chosen design on the twin runs the search used
    Performance measured;         ///< the same on runs with other noise (fresh seeds)
    Performance currentMeasured;  ///< the gains in use on those same runs
    /// Tests ("step", "push", "hold") on which no design meeting the request beat the gains
    /// in use during the search; empty when the chosen one beats them on all three.
    std::vector<std::string> notBetterOn;
    int twinRuns = 0;  ///< closed-loop runs the tuning took
};

/// Reports progress in [0, 1]; return false to cancel.
using TuneProgress = std::function<bool(double fraction)>;

/// Thrown when a TuneProgress asked to stop.
class TuneCancelled : public std::exception {
  public:
    const char* what() const noexcept override { return "tuning cancelled"; }
};

/// The gains `design` gives on `twin`, with the derivative filter and prediction delay the model
/// calls for: the delay is the link, half a PWM frame and the servo's response; the filter is a
/// quarter of a camera frame.
control::ControllerGains modelledGains(const twin::TwinParams& twin,
                                       const SecondOrderDesign& design);

/// `gains` with their commands turning no faster than `twin`'s servos (a slower limit of their
/// own is kept): what the tuner tries where the gains in use drop the ball without it.
control::ControllerGains pacedForServos(control::ControllerGains gains,
                                        const twin::TwinParams& twin);

/// `gains` predicting the ball two thirds as far ahead: what the tuner tries first where the
/// gains in use miss the overshoot asked.
control::ControllerGains withShorterPrediction(control::ControllerGains gains);

/// The noise seeds a tune checks its answer and the gains in use on (seeds 7-18, none of them the
/// search's own): the figures `tune` prints are these seeds', as `sim --gains-file` runs them.
const std::vector<std::uint64_t>& checkSeeds();

/// Designs gains for `request` on the twin `twin` of `rig`: pole placement on the ball's double
/// integrator gives a family of PD designs (damping ratio, settling time); each is run on the
/// twin, with its dead time, servo slew, backlash, dead band, PWM ticks and camera, and the one
/// whose measured step meets the request, with the best push and hold, is chosen. Throws
/// std::invalid_argument for an invalid request, TuneCancelled if `progress` says stop.
TuneResult tuneController(const config::RigConfig& rig, const twin::TwinParams& twin,
                          const TuneRequest& request, const TuneProgress& progress = {});

}  // namespace ballplate::tuning
