// Firmware settings: held in RAM, stored in EEPROM behind a version byte and a CRC.
#ifndef BP_SETTINGS_H
#define BP_SETTINGS_H

#include <stdint.h>

#define BP_SETTINGS_VERSION 1

struct ServoSettings {
    uint8_t channel;   // PCA9685 output
    int8_t direction;  // 1, or −1 to mirror the pulse about neutral
    int16_t trimUs;    // added after mirroring
    uint16_t minUs;    // every pulse is clamped to min..max
    uint16_t maxUs;
    uint16_t neutralUs;  // the level plate; boot and watchdog go here
};

struct Settings {
    uint8_t version;
    ServoSettings servo[3];
    uint16_t watchdogMs;
    uint16_t pwmHz;
    uint32_t oscillatorHz;
    uint8_t bootMode;  // 0: servos at neutral on boot, 1: unpowered
    uint16_t crc;      // CRC-16 of everything above
};

enum SettingsLoad { SETTINGS_LOADED = 0, SETTINGS_BAD_CRC = 1, SETTINGS_OLD_VERSION = 2 };

// The factory settings.
void settingsDefaults(Settings& s);
// Loads from EEPROM; on a bad CRC or another version, loads the defaults and says why.
SettingsLoad settingsLoad(Settings& s);
// Stores in EEPROM (only changed bytes are written). False if the read-back differs.
bool settingsSave(Settings& s);
// Checks every field and the channels' layout; 0 if fine, else a BP_ERR_* code.
uint8_t settingsValidate(const Settings& s);
// Sets `key` to `value` if the result validates; returns BP_OK or a BP_ERR_* code.
uint8_t settingsPut(Settings& s, const char* key, int32_t value);
// Reads `key`; returns BP_OK or BP_ERR_UNKNOWN_KEY.
uint8_t settingsGet(const Settings& s, const char* key, int32_t* value);

#endif
