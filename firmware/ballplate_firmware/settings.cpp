#include "settings.h"

#include <avr/eeprom.h>
#include <stddef.h>
#include <string.h>

#include "bp_codes.h"
#include "bp_protocol.h"

namespace {

// Where the block lives in EEPROM; address 0 is avoided (the cell most often worn by others).
uint8_t* const kEepromAddress = (uint8_t*)16;
const uint8_t kCrcSpan = offsetof(Settings, crc);

uint16_t crcOf(const Settings& s) { return bp_crc16((const char*)&s, kCrcSpan); }

// "trim2" → field "trim", servo index 1; "wdt" → field "wdt", index −1.
int8_t splitKey(const char* key, char* field) {
    const size_t n = strlen(key);
    if (n >= 2 && key[n - 1] >= '1' && key[n - 1] <= '3') {
        memcpy(field, key, n - 1);
        field[n - 1] = '\0';
        return (int8_t)(key[n - 1] - '1');
    }
    strcpy(field, key);
    return -1;
}

}  // namespace

void settingsDefaults(Settings& s) {
    memset(&s, 0, sizeof(s));
    s.version = BP_SETTINGS_VERSION;
    // The level plate of calib/rig.json (horn at 30.74° plus each servo's horn-level angle).
    static const uint16_t kNeutral[3] = {1086, 953, 975};
    for (uint8_t i = 0; i < 3; ++i) {
        s.servo[i].channel = i;
        s.servo[i].direction = 1;
        s.servo[i].trimUs = 0;
        s.servo[i].minUs = 550;
        s.servo[i].maxUs = 2450;
        s.servo[i].neutralUs = kNeutral[i];
    }
    s.watchdogMs = 250;
    s.pwmHz = 50;
    s.oscillatorHz = 25000000UL;
    s.bootMode = 0;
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
    if (result != SETTINGS_LOADED) settingsDefaults(s);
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
    uint8_t low = 15, high = 0;
    for (uint8_t i = 0; i < 3; ++i) {
        const ServoSettings& v = s.servo[i];
        if (v.channel > 15) return BP_ERR_OUT_OF_RANGE;
        for (uint8_t j = 0; j < i; ++j) {
            if (s.servo[j].channel == v.channel) return BP_ERR_OUT_OF_RANGE;
        }
        if (v.channel < low) low = v.channel;
        if (v.channel > high) high = v.channel;
        if (v.direction != 1 && v.direction != -1) return BP_ERR_OUT_OF_RANGE;
        if (v.trimUs < -300 || v.trimUs > 300) return BP_ERR_OUT_OF_RANGE;
        if (v.minUs < BP_PULSE_FLOOR_US || v.maxUs > BP_PULSE_CEIL_US) return BP_ERR_OUT_OF_RANGE;
        if (!(v.minUs < v.neutralUs && v.neutralUs < v.maxUs)) return BP_ERR_OUT_OF_RANGE;
    }
    if (high - low > 6) return BP_ERR_OUT_OF_RANGE;  // one I2C burst must hold them all
    if (s.watchdogMs < 20 || s.watchdogMs > 5000) return BP_ERR_OUT_OF_RANGE;
    if (s.pwmHz < 40 || s.pwmHz > 200) return BP_ERR_OUT_OF_RANGE;
    if (s.oscillatorHz < 23000000UL || s.oscillatorHz > 27000000UL) return BP_ERR_OUT_OF_RANGE;
    if (s.bootMode > 1) return BP_ERR_OUT_OF_RANGE;
    return BP_OK;
}

uint8_t settingsGet(const Settings& s, const char* key, int32_t* value) {
    char field[8];
    const int8_t i = splitKey(key, field);
    if (i >= 0) {
        const ServoSettings& v = s.servo[i];
        if (!strcmp(field, "ch")) *value = v.channel;
        else if (!strcmp(field, "dir")) *value = v.direction;
        else if (!strcmp(field, "trim")) *value = v.trimUs;
        else if (!strcmp(field, "min")) *value = v.minUs;
        else if (!strcmp(field, "max")) *value = v.maxUs;
        else if (!strcmp(field, "neu")) *value = v.neutralUs;
        else return BP_ERR_UNKNOWN_KEY;
        return BP_OK;
    }
    if (!strcmp(field, "wdt")) *value = s.watchdogMs;
    else if (!strcmp(field, "freq")) *value = s.pwmHz;
    else if (!strcmp(field, "osc")) *value = (int32_t)s.oscillatorHz;
    else if (!strcmp(field, "boot")) *value = s.bootMode;
    else return BP_ERR_UNKNOWN_KEY;
    return BP_OK;
}

uint8_t settingsPut(Settings& s, const char* key, int32_t value) {
    int32_t current = 0;
    if (settingsGet(s, key, &current) != BP_OK) return BP_ERR_UNKNOWN_KEY;
    if (value < -100000L || value > 30000000L) return BP_ERR_OUT_OF_RANGE;
    Settings next = s;
    char field[8];
    const int8_t i = splitKey(key, field);
    if (i >= 0) {
        ServoSettings& v = next.servo[i];
        if (!strcmp(field, "ch")) v.channel = (uint8_t)(value < 0 || value > 255 ? 255 : value);
        else if (!strcmp(field, "dir")) v.direction = (int8_t)(value < -1 || value > 1 ? 0 : value);
        else if (!strcmp(field, "trim")) v.trimUs = (int16_t)(value < -1000 || value > 1000 ? 1000 : value);
        else if (!strcmp(field, "min")) v.minUs = (uint16_t)(value < 0 || value > 9999 ? 0 : value);
        else if (!strcmp(field, "max")) v.maxUs = (uint16_t)(value < 0 || value > 9999 ? 9999 : value);
        else v.neutralUs = (uint16_t)(value < 0 || value > 9999 ? 0 : value);
    } else if (!strcmp(field, "wdt")) {
        next.watchdogMs = (uint16_t)(value < 0 || value > 60000 ? 0 : value);
    } else if (!strcmp(field, "freq")) {
        next.pwmHz = (uint16_t)(value < 0 || value > 60000 ? 0 : value);
    } else if (!strcmp(field, "osc")) {
        next.oscillatorHz = (uint32_t)(value < 0 ? 0 : value);
    } else {
        next.bootMode = (uint8_t)(value < 0 || value > 255 ? 255 : value);
    }
    const uint8_t status = settingsValidate(next);
    if (status != BP_OK) return status;
    s = next;
    return BP_OK;
}
