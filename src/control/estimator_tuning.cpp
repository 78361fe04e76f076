#include "ballplate/control/estimator_tuning.hpp"

#include <cmath>

namespace ballplate::control {

std::string EstimatorTuning::validate() const {
    if (!std::isfinite(actuationDelayS) || actuationDelayS < 0.0 || actuationDelayS > 0.5)
        return "actuation delay must be 0..0.5 s";
    if (!std::isfinite(accelerationNoiseMps2) || accelerationNoiseMps2 <= 0.0 ||
        accelerationNoiseMps2 > 10.0)
        return "acceleration noise must be in (0, 10] m/s²";
    if (!std::isfinite(biasDriftMps2PerRootS) || biasDriftMps2PerRootS < 0.0 ||
        biasDriftMps2PerRootS > 10.0)
        return "bias drift must be 0..10 m/s² per √s";
    if (!std::isfinite(heldBiasDriftShare) || heldBiasDriftShare < 0.0 || heldBiasDriftShare > 1.0)
        return "held bias drift share must be 0..1";
    return {};
}

}  // namespace ballplate::control
