#include "ballplate/twin/twin_rig.hpp"

#include "ballplate/kinematics/inverse_kinematics.hpp"

namespace ballplate::twin {

TwinRig::TwinRig(DigitalTwin& twin) : twin_(twin) {}

bool TwinRig::activate() {
    active_ = true;
    return true;
}

void TwinRig::deactivate() {
    // Level, as the firmware would: the neutral pulses of the rig configuration.
    const auto& config = twin_.rig();
    if (const auto pulses = config.servoMap().pulsesUsFor(config.levelServoRad())) {
        write(pulses.value(), twin_.timeS());
    }
    active_ = false;
}

void TwinRig::write(const std::array<double, 3>& pulsesUs, double nowS) {
    pending_.push_back({nowS + twin_.params().linkLatencyS, pulsesUs});
    ++sent_;
}

void TwinRig::advanceTo(double timeS) {
    while (!pending_.empty() && pending_.front().atS <= timeS) {
        twin_.advanceTo(pending_.front().atS);
        twin_.writePulses(pending_.front().pulsesUs);
        pending_.pop_front();
    }
    twin_.advanceTo(timeS);
}

rig::RigHealth TwinRig::health() const {
    rig::RigHealth h;
    h.connected = active_;
    h.firmwareVersion = "twin";
    h.setpointsSent = sent_;
    h.roundTripS = 2.0 * twin_.params().linkLatencyS;
    return h;
}

}  // namespace ballplate::twin
