#include "ballplate/control/hold_watch.hpp"

#include <cmath>
#include <stdexcept>

namespace ballplate::control {

HoldWatch::HoldWatch(double bandM, double forS) : bandM_(bandM), forS_(forS) {
    if (!(bandM > 0.0) || !std::isfinite(bandM) || !(forS >= 0.0) || !std::isfinite(forS))
        throw std::invalid_argument("a hold needs a band > 0 and a time >= 0");
}

bool HoldWatch::note(bool setpointAtRest, double errorM, double timeS) {
    if (!setpointAtRest || !(errorM <= bandM_)) {
        since_ = false;
        held_ = false;
        return false;
    }
    if (!since_) {
        since_ = true;
        sinceS_ = timeS;
    }
    held_ = timeS - sinceS_ >= forS_;
    return held_;
}

}  // namespace ballplate::control
