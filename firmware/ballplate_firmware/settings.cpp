#include "settings.h"

#include <avr/eeprom.h>
#include <avr/pgmspace.h>
#include <stddef.h>
#include <string.h>

#include "bp_codes.h"
#include "bp_protocol.h"
#include "bp_settings_table.h"

namespace {

// Where the block lives in EEPROM; address 0 is avoided (the cell most often worn by others).
uint8_t* const kEepromAddress = (uint8_t*)16;
const uint8_t kCrcSpan = offsetof(Settings, crc);

uint16_t crcOf(const Settings& s) {
    return bp_crc16((const char*)&s, kCrcSpan);
}

// The table lives in flash: one entry copied out when needed.
bp_setting_key entry(uint8_t index) {
    bp_setting_key e;
    memcpy_P(&e, &BP_SETTING_KEYS[index], sizeof(e));
    return e;
}

// "trim2" → BP_SET_TRIM, servo 1; "wdt" → BP_SET_WATCHDOG; false for no such key.
bool findKey(const char* key, uint8_t* index, uint8_t* servo) {
    const size_t n = strlen(key);
    for (uint8_t i = 0; i < BP_SETTING_COUNT; ++i) {
        const bp_setting_key e = entry(i);
        const size_t len = strlen(e.name);
        if (e.perServo) {
            if (n == len + 1 && !strncmp(key, e.name, len) && key[len] >= '1' && key[len] <= '3') {
                *index = i;
                *servo = (uint8_t)(key[len] - '1');
                return true;
            }
        } else if (!strcmp(key, e.name)) {
            *index = i;
            *servo = 0;
            return true;
        }
    }
    return false;
}

int32_t field(const Settings& s, uint8_t index, uint8_t servo) {
    const ServoSettings& v = s.servo[servo];
    switch (index) {
        case BP_SET_CHANNEL:
            return v.channel;
        case BP_SET_DIRECTION:
            return v.direction;
        case BP_SET_TRIM:
            return v.trimUs;
        case BP_SET_MIN:
            return v.minUs;
        case BP_SET_MAX:
            return v.maxUs;
        case BP_SET_NEUTRAL:
            return v.neutralUs;
        case BP_SET_WATCHDOG:
            return s.watchdogMs;
        case BP_SET_FREQUENCY:
            return s.pwmHz;
        case BP_SET_OSCILLATOR:
            return (int32_t)s.oscillatorHz;
        default:
            return s.bootMode;
    }
}

// Stores a value already checked against the table's range, so every cast below is exact.
void setField(Settings& s, uint8_t index, uint8_t servo, int32_t value) {
    ServoSettings& v = s.servo[servo];
    switch (index) {
        case BP_SET_CHANNEL:
            v.channel = (uint8_t)value;
            break;
        case BP_SET_DIRECTION:
            v.direction = (int8_t)value;
            break;
        case BP_SET_TRIM:
            v.trimUs = (int16_t)value;
            break;
        case BP_SET_MIN:
            v.minUs = (uint16_t)value;
            break;
        case BP_SET_MAX:
            v.maxUs = (uint16_t)value;
            break;
        case BP_SET_NEUTRAL:
            v.neutralUs = (uint16_t)value;
            break;
        case BP_SET_WATCHDOG:
            s.watchdogMs = (uint16_t)value;
            break;
        case BP_SET_FREQUENCY:
            s.pwmHz = (uint16_t)value;
            break;
        case BP_SET_OSCILLATOR:
            s.oscillatorHz = (uint32_t)value;
            break;
        default:
            s.bootMode = (uint8_t)value;
            break;
    }
}

}  // namespace

void settingsDefaults(Settings& s) {
    memset(&s, 0, sizeof(s));
    s.version = BP_SETTINGS_VERSION;
    for (uint8_t i = 0; i < BP_SETTING_COUNT; ++i) {
        const bp_setting_key e = entry(i);
        for (uint8_t servo = 0; servo < (e.perServo ? 3 : 1); ++servo)
            setField(s, i, servo, e.defaults[servo]);
    }
    s.crc = crcOf(s);
}

SettingsLoad settingsLoad(Settings& s) {
    eeprom_read_block(&s, kEepromAddress, sizeof(s));
    SettingsLoad result = SETTINGS_LOADED;
    if (s.version != BP_SETTINGS_VERSION) {
        result = SETTINGS_OLD_VERSION;
    } else if (s.crc != crcOf(s) || settingsValidate(s) != BP_OK) {
        result = SETTINGS_BAD_CRC;
    }
    if (result != SETTINGS_LOADED)
        settingsDefaults(s);
    return result;
}

bool settingsSave(Settings& s) {
    s.crc = crcOf(s);
    eeprom_update_block(&s, kEepromAddress, sizeof(s));
    Settings check;
    eeprom_read_block(&check, kEepromAddress, sizeof(check));
    return memcmp(&check, &s, sizeof(s)) == 0;
}

uint8_t settingsValidate(const Settings& s) {
    for (uint8_t i = 0; i < BP_SETTING_COUNT; ++i) {
        const bp_setting_key e = entry(i);
        for (uint8_t servo = 0; servo < (e.perServo ? 3 : 1); ++servo) {
            const int32_t value = field(s, i, servo);
            if (value < e.min || value > e.max)
                return BP_ERR_OUT_OF_RANGE;
        }
    }
    uint8_t low = 15, high = 0;
    for (uint8_t i = 0; i < 3; ++i) {
        const ServoSettings& v = s.servo[i];
        for (uint8_t j = 0; j < i; ++j) {
            if (s.servo[j].channel == v.channel)
                return BP_ERR_OUT_OF_RANGE;
        }
        if (v.channel < low)
            low = v.channel;
        if (v.channel > high)
            high = v.channel;
        if (v.direction == 0)
            return BP_ERR_OUT_OF_RANGE;
        if (!(v.minUs < v.neutralUs && v.neutralUs < v.maxUs))
            return BP_ERR_OUT_OF_RANGE;
    }
    if (high - low > 6)
        return BP_ERR_OUT_OF_RANGE;  // one I2C burst must hold them all
    return BP_OK;
}

uint8_t settingsGet(const Settings& s, const char* key, int32_t* value) {
    uint8_t index = 0, servo = 0;
    if (!findKey(key, &index, &servo))
        return BP_ERR_UNKNOWN_KEY;
    *value = field(s, index, servo);
    return BP_OK;
}

uint8_t settingsPut(Settings& s, const char* key, int32_t value) {
    uint8_t index = 0, servo = 0;
    if (!findKey(key, &index, &servo))
        return BP_ERR_UNKNOWN_KEY;
    const bp_setting_key e = entry(index);
    if (value < e.min || value > e.max)
        return BP_ERR_OUT_OF_RANGE;
    Settings next = s;
    setField(next, index, servo, value);
    const uint8_t status = settingsValidate(next);
    if (status != BP_OK)
        return status;
    s = next;
    return BP_OK;
}
