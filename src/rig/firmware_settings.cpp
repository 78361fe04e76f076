#include "ballplate/rig/firmware_settings.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "ballplate/common/event_log.hpp"
#include "bp_settings_table.h"

namespace ballplate::rig {

long readFirmwareSetting(link::FirmwareLink& firmware, const std::string& key) {
    const link::Reply reply = firmware.request("GET " + key);
    if (!reply.ok)
        throw link::LinkError(firmware.port() + ": cannot read the firmware setting " + key);
    const auto equals = reply.payload.find('=');
    const std::string text = equals == std::string::npos ? "" : reply.payload.substr(equals + 1);
    errno = 0;
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (equals == std::string::npos || reply.payload.substr(0, equals) != key || text.empty() ||
        *end != '\0' || errno == ERANGE) {
        throw link::LinkError(firmware.port() + ": the firmware answered GET " + key + " with '" +
                              reply.payload.substr(0, 40) + "', not " + key +
                              "=<integer>: not a firmware this host can trust");
    }
    return value;
}

std::vector<std::string> firmwareSettingKeys() {
    std::vector<std::string> keys;
    for (const bp_setting_key& key : BP_SETTING_KEYS) {
        if (!key.perServo) {
            keys.emplace_back(key.name);
            continue;
        }
        for (int servo = 1; servo <= 3; ++servo)
            keys.push_back(key.name + std::to_string(servo));
    }
    return keys;
}

std::vector<FirmwareSetting> firmwareSettingsFor(const config::RigConfig& rig) {
    const auto servos = rig.servoMap();
    const auto level = rig.reachableTilt().solve({});
    std::vector<FirmwareSetting> out;
    for (int leg = 0; leg < 3; ++leg) {
        const std::string n = std::to_string(leg + 1);
        const auto& servo = servos.calibration(leg);
        out.emplace_back("ch" + n, servo.channel);
        out.emplace_back("dir" + n, 1);
        out.emplace_back("trim" + n, 0);
        out.emplace_back("min" + n, std::lround(std::ceil(servo.pulseMinUs)));
        out.emplace_back("max" + n, std::lround(std::floor(servo.pulseMaxUs)));
        if (level) {
            const auto pulse = servos.pulseUsFor(leg, level.value().servoRad[leg]);
            if (pulse)
                out.emplace_back("neu" + n, std::lround(pulse.value()));
        }
    }
    // What the safety and the pulses' timing rest on: the host's pulses assume the rig file's
    // PWM frequency and oscillator, and its stream keeps a watchdog of at most this long fed.
    out.emplace_back("freq", std::lround(rig.pwmFrequencyHz));
    out.emplace_back("osc", std::lround(rig.pca9685OscillatorHz));
    out.emplace_back("wdt", kLongestSafeWatchdogMs);
    return out;
}

std::vector<std::string> compareFirmwareSettings(link::FirmwareLink& firmware,
                                                 const std::vector<FirmwareSetting>& expected) {
    std::vector<std::string> differences;
    for (const auto& [key, value] : expected) {
        const long actual = readFirmwareSetting(firmware, key);
        // A shorter watchdog than the host expects is safer still; only a longer one differs.
        const bool differs = key == "wdt" ? actual > value : actual != value;
        if (differs) {
            differences.push_back(key + ": firmware " + std::to_string(actual) + ", rig file " +
                                  std::to_string(value));
        }
    }
    return differences;
}

void writeFirmwareSettings(link::FirmwareLink& firmware,
                           const std::vector<FirmwareSetting>& settings) {
    // The firmware checks the whole block on every PUT (no two servos on one channel, each
    // neutral inside its range), so one order cannot suit every change: a value refused now
    // may be taken once another has moved. Retry until nothing more goes in.
    std::vector<FirmwareSetting> pending = settings;
    for (int pass = 0; pass < 4 && !pending.empty(); ++pass) {
        std::vector<FirmwareSetting> refused;
        for (const auto& [key, value] : pending) {
            if (!firmware.request("PUT " + key + " " + std::to_string(value)).ok)
                refused.emplace_back(key, value);
        }
        if (refused.size() == pending.size() && !refused.empty()) {
            // A swap of channels: park one servo on a free channel next to the others.
            for (const auto& [key, value] : refused) {
                if (key.rfind("ch", 0) == 0) {
                    const long current = readFirmwareSetting(firmware, key);
                    for (int free = 0; free < 16; ++free) {
                        if (free != current && free != value &&
                            firmware.request("PUT " + key + " " + std::to_string(free)).ok)
                            break;
                    }
                    break;
                }
            }
        }
        pending = std::move(refused);
    }
    std::string written;
    for (const auto& [key, value] : settings)
        written += " " + key + "=" + std::to_string(value);
    common::logEvent(pending.empty() ? common::LogLevel::Info : common::LogLevel::Error, "link",
                     firmware.port() + ": firmware settings written:" + written +
                         (pending.empty() ? ""
                                          : " (" + std::to_string(pending.size()) +
                                                " refused by the firmware)"));
    if (!pending.empty()) {
        throw link::LinkError(firmware.port() + ": the firmware refused " + pending.front().first +
                              "=" + std::to_string(pending.front().second));
    }
    if (!firmware.request("SAVE", std::chrono::milliseconds(500)).ok)
        throw link::LinkError(firmware.port() + ": the firmware could not store its settings");
}

}  // namespace ballplate::rig
