/* The firmware's settings: every key, its range and its default, in one table that the
 * firmware checks against and the host lists from. PROTOCOL.md's Settings table says the same
 * (a host test compares the two). Rules between fields (distinct channels, min < neutral < max)
 * are the firmware's settingsValidate(). */
#ifndef BP_SETTINGS_TABLE_H
#define BP_SETTINGS_TABLE_H

#include <stdint.h>

#ifdef __AVR__
#include <avr/pgmspace.h>
#define BP_IN_FLASH PROGMEM
#else
#define BP_IN_FLASH
#endif

/* Indices into BP_SETTING_KEYS, in its order. */
enum bp_setting {
    BP_SET_CHANNEL = 0,
    BP_SET_DIRECTION,
    BP_SET_TRIM,
    BP_SET_MIN,
    BP_SET_MAX,
    BP_SET_NEUTRAL,
    BP_SET_WATCHDOG,
    BP_SET_FREQUENCY,
    BP_SET_OSCILLATOR,
    BP_SET_BOOT,
    BP_SETTING_COUNT
};

struct bp_setting_key {
    char name[5];        /* "trim": per servo as "trim1".."trim3" */
    uint8_t perServo;    /* 1: one value per servo */
    int32_t min, max;    /* the range a value must lie in, inclusive */
    int32_t defaults[3]; /* per servo (or [0] alone) */
};

static const struct bp_setting_key BP_SETTING_KEYS[BP_SETTING_COUNT] BP_IN_FLASH = {
    {"ch", 1, 0, 15, {0, 1, 2}},
    {"dir", 1, -1, 1, {1, 1, 1}}, /* 0 is refused by settingsValidate */
    {"trim", 1, -300, 300, {0, 0, 0}},
    {"min", 1, 400, 2600, {550, 550, 550}},
    {"max", 1, 400, 2600, {2450, 2450, 2450}},
    /* The level plate of calib/rig.json (horn at 30.74° plus each servo's horn-level angle). */
    {"neu", 1, 400, 2600, {1086, 953, 975}},
    {"wdt", 0, 20, 5000, {250, 0, 0}},
    {"freq", 0, 40, 200, {50, 0, 0}},
    {"osc", 0, 23000000L, 27000000L, {25000000L, 0, 0}},
    {"boot", 0, 0, 1, {0, 0, 0}},
};

#endif
