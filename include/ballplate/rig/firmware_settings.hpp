#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ballplate/config/rig_config.hpp"
#include "ballplate/link/firmware_link.hpp"

namespace ballplate::rig {

/// One firmware setting (its PROTOCOL.md key) and its value.
using FirmwareSetting = std::pair<std::string, long>;

/// The longest firmware watchdog the host accepts, ms: a stalled host leaves the plate at its
/// last tilt for at most this long.
constexpr long kLongestSafeWatchdogMs = 250;

/// Reads one setting with GET; throws link::LinkError if it is not answered, or if the reply is
/// not `key=<integer>` (a firmware that answers nonsense is refused, never guessed at).
long readFirmwareSetting(link::FirmwareLink& firmware, const std::string& key);

/// Every firmware setting key ("ch1" … "ch3", …, "boot"), from the firmware's own table.
std::vector<std::string> firmwareSettingKeys();

/// The firmware's per-servo settings the host's pulses assume, from the rig file: each servo's
/// channel, direction +1 and no trim (the host maps and trims), its pulse range, and as neutral
/// the pulse of the level plate (where the firmware eases on LEVEL, an alarm or at boot); the
/// PWM frequency and oscillator; and the watchdog, which may be shorter but not longer.
std::vector<FirmwareSetting> firmwareSettingsFor(const config::RigConfig& rig);

/// Where the firmware's settings differ from `expected`, one line each ("neu1: firmware 1086,
/// rig file 1090"); empty when they agree. Throws link::LinkError if a setting cannot be read.
std::vector<std::string> compareFirmwareSettings(link::FirmwareLink& firmware,
                                                 const std::vector<FirmwareSetting>& expected);

/// Writes `settings` to the firmware and stores them in its EEPROM; throws link::LinkError
/// naming the first setting refused.
void writeFirmwareSettings(link::FirmwareLink& firmware,
                           const std::vector<FirmwareSetting>& settings);

}  // namespace ballplate::rig
