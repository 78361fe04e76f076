#pragma once

#include <limits>

#include "ballplate/control/pid_gains.hpp"

namespace ballplate::control {

/// One PID loop on one plate axis. Derivative on the measurement (filtered), so setpoint steps
/// never kick; the integral is kept in output units, so gain changes never jump the output;
/// conditional integration stops wind-up against the output limit.
class PidAxis {
  public:
    /// A loop with validated `gains` (throws std::invalid_argument otherwise).
    explicit PidAxis(const PidGains& gains);

    /// Swaps gains without a jump in the output: for the same error and rate the next output
    /// is unchanged and the difference fades out over kTransferFadeS (throws
    /// std::invalid_argument if invalid).
    void setGains(const PidGains& gains);
    const PidGains& gains() const { return gains_; }

    /// Forgets all state: integral, derivative filter, previous measurement.
    void reset();
    /// Starts so that the first update, with the ball where it is now, outputs `currentOutput`
    /// (enabling does not jerk the plate); the difference to normal control then fades out
    /// over kTransferFadeS, leaving the integral untouched.
    void startFrom(double setpoint, double measurement, double currentOutput);

    /// How long a bumpless start takes to hand over to normal control (time constant).
    static constexpr double kTransferFadeS = 0.25;

    /// One step: error = setpoint − measurement after `dtS` seconds (measured, > 0).
    /// `setpointRate` is the setpoint's own velocity (0 for a fixed point). Output within ±limit.
    /// The first step after reset() or a blind step only restarts: no rate, no integration.
    /// `measuredRate`, if finite, is the measurement's rate from an estimator; otherwise the
    /// loop differentiates successive measurements. Either way the derivative is filtered.
    double update(double setpoint, double setpointRate, double measurement, double dtS,
                  double outputLimit, double measuredRate = kDifferentiate);

    /// Pass as `measuredRate` to differentiate the measurements.
    static constexpr double kDifferentiate = std::numeric_limits<double>::quiet_NaN();
    /// A step without a measurement (ball not seen): the integrator is frozen, the output is the
    /// integral term alone, and the next measurement restarts the derivative without a kick.
    double updateWithoutMeasurement(double outputLimit);
    /// Tells the loop the output actually applied after other limits; undoes this step's
    /// integration if it pushed further into that limit.
    void applied(double appliedOutput);

    double integralTerm() const { return integral_; }

  private:
    PidGains gains_;
    double integral_ = 0.0;      // in output units
    double filteredRate_ = 0.0;  // d(error)/dt estimate, filtered
    double previousMeasurement_ = 0.0;
    double lastError_ = 0.0;
    bool havePrevious_ = false;
    double lastIncrement_ = 0.0;
    double lastOutput_ = 0.0;
    double transfer_ = 0.0;  // fading offset from a bumpless start
};

}  // namespace ballplate::control
