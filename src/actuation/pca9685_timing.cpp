#include "ballplate/actuation/pca9685_timing.hpp"

#include <algorithm>
#include <cmath>

namespace ballplate::actuation {

Pca9685Timing::Pca9685Timing(double requestedHz, double oscillatorHz) {
    // Datasheet 7.3.5: prescale = round(osc / (4096 · f)) − 1, limited to 3..255.
    prescale_ = std::clamp(static_cast<int>(std::lround(oscillatorHz / (4096.0 * requestedHz))) - 1,
                           3, 255);
    frequencyHz_ = oscillatorHz / (4096.0 * (prescale_ + 1));
    tickUs_ = 1e6 / (frequencyHz_ * 4096.0);
}

int Pca9685Timing::ticksFor(double pulseUs) const {
    if (!std::isfinite(pulseUs))
        return 0;
    return std::clamp(static_cast<int>(std::lround(pulseUs / tickUs_)), 0, 4095);
}

}  // namespace ballplate::actuation
