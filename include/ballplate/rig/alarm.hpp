#pragma once

#include <string>

namespace ballplate::rig {

/// What a firmware alarm code (PROTOCOL.md's !alarm:N) means, and what to do, for people.
inline std::string alarmMeaning(int code) {
    switch (code) {
        case 1:
            return "the firmware's watchdog fired (no setpoint in time: the loop or the link "
                   "stalled); the plate eased to level";
        case 2:
            return "stop byte received (E-stop); the plate eased to level";
        case 3:
            return "the PCA9685 did not answer on I2C (wiring or servo power); outputs are "
                   "not driven";
        default:
            return "unknown alarm";
    }
}

}  // namespace ballplate::rig
