#pragma once

namespace ballplate::actuation {

/// The PCA9685's real output timing: the prescaler it would be programmed with for a requested
/// frequency, the frequency that gives, and the 12-bit tick a pulse is rounded to.
class Pca9685Timing {
  public:
    /// Timing for `requestedHz` from an oscillator of `oscillatorHz` (25 MHz nominal).
    Pca9685Timing(double requestedHz, double oscillatorHz);

    int prescale() const { return prescale_; }
    /// The PWM frequency actually produced.
    double frequencyHz() const { return frequencyHz_; }
    double periodS() const { return 1.0 / frequencyHz_; }
    /// One count of the 12-bit counter, in microseconds (4.88 µs at 50 Hz).
    double tickUs() const { return tickUs_; }
    /// The on-time in ticks nearest to `pulseUs`, within 0..4095.
    int ticksFor(double pulseUs) const;
    /// The pulse a servo really sees for `pulseUs` after tick rounding.
    double quantizedUs(double pulseUs) const { return ticksFor(pulseUs) * tickUs_; }

  private:
    int prescale_;
    double frequencyHz_;
    double tickUs_;
};

}  // namespace ballplate::actuation
