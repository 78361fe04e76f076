#include "ballplate/control/pid_axis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ballplate::control {
namespace {

void requireValid(const PidGains& gains) {
    if (auto problem = gains.validate(); !problem.empty())
        throw std::invalid_argument(problem);
}

}  // namespace

PidAxis::PidAxis(const PidGains& gains) : gains_(gains) {
    requireValid(gains);
}

void PidAxis::setGains(const PidGains& gains) {
    requireValid(gains);
    // The integral is held in output units, so a new Ki only changes how fast it grows. A new
    // Kp or Kd would change the output at once for the same error and rate: the difference
    // goes into the fading transfer term instead, and so does the integral when Ki goes to 0.
    if (havePrevious_) {
        transfer_ += (gains_.kpRadPerM - gains.kpRadPerM) * lastError_ +
                     (gains_.kdRadSPerM - gains.kdRadSPerM) * filteredRate_;
    }
    if (gains.kiRadPerMS == 0.0) {
        transfer_ += integral_;
        integral_ = 0.0;
    }
    gains_ = gains;
}

void PidAxis::reset() {
    integral_ = 0.0;
    lastError_ = 0.0;
    filteredRate_ = 0.0;
    havePrevious_ = false;
    lastIncrement_ = 0.0;
    lastOutput_ = 0.0;
    transfer_ = 0.0;
}

void PidAxis::startFrom(double setpoint, double measurement, double currentOutput) {
    reset();
    previousMeasurement_ = measurement;
    havePrevious_ = true;
    // An unmoved ball then gives no rate, so the first output is P + transfer.
    transfer_ = currentOutput - gains_.kpRadPerM * (setpoint - measurement);
    lastOutput_ = currentOutput;
}

double PidAxis::update(double setpoint, double setpointRate, double measurement, double dtS,
                       double outputLimit, double measuredRate) {
    if (!std::isfinite(measurement) || !std::isfinite(setpoint))
        return lastOutput_;
    // Without a previous measurement (start, or the ball was lost) this is a restart step:
    // no rate and no integration, so re-acquiring the ball never kicks the plate.
    const bool restart = !havePrevious_;
    if (!restart && (!(dtS > 0.0) || !std::isfinite(dtS)))
        return lastOutput_;
    const double error = setpoint - measurement;
    lastError_ = error;
    if (restart) {
        filteredRate_ = 0.0;
    } else {
        const double rate =
            std::isfinite(measuredRate) ? measuredRate : (measurement - previousMeasurement_) / dtS;
        const double rawRate = (std::isfinite(setpointRate) ? setpointRate : 0.0) - rate;
        const double blend = dtS / (gains_.derivativeFilterS + dtS);
        filteredRate_ += blend * (rawRate - filteredRate_);
    }
    previousMeasurement_ = measurement;
    havePrevious_ = true;

    const double proportional = gains_.kpRadPerM * error;
    const double derivative = gains_.kdRadSPerM * filteredRate_;
    double increment = restart ? 0.0 : gains_.kiRadPerMS * error * dtS;
    const double unclamped = proportional + integral_ + increment + derivative + transfer_;
    // Conditional integration: never integrate further into saturation.
    if (std::abs(unclamped) > outputLimit && increment * unclamped > 0.0)
        increment = 0.0;
    integral_ = std::clamp(integral_ + increment, -outputLimit, outputLimit);
    lastIncrement_ = increment;
    lastOutput_ =
        std::clamp(proportional + integral_ + derivative + transfer_, -outputLimit, outputLimit);
    if (!restart)
        transfer_ *= std::exp(-dtS / kTransferFadeS);
    return lastOutput_;
}

double PidAxis::updateWithoutMeasurement(double outputLimit) {
    havePrevious_ = false;
    filteredRate_ = 0.0;
    lastIncrement_ = 0.0;
    transfer_ = 0.0;  // blind, there is nothing to be bumpless against
    lastOutput_ = std::clamp(integral_, -outputLimit, outputLimit);
    return lastOutput_;
}

void PidAxis::applied(double appliedOutput) {
    const bool limitedFurther = std::abs(appliedOutput) < std::abs(lastOutput_) - 1e-12;
    if (limitedFurther && lastIncrement_ * lastOutput_ > 0.0)
        integral_ -= lastIncrement_;
    lastIncrement_ = 0.0;
    lastOutput_ = appliedOutput;
}

}  // namespace ballplate::control
