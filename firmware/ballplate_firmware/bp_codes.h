/* Codes shared by the ballplate firmware and the host: see firmware/PROTOCOL.md. */
#ifndef BP_CODES_H
#define BP_CODES_H

#define BP_PROTOCOL_VERSION 1
#define BP_FIRMWARE_VERSION "1.0.1"

/* A command line's body, before "*CRC\n", is at most this long. */
#define BP_MAX_LINE 63
/* A reply or push line is at most this long, CRC and newline included. */
#define BP_MAX_REPLY 100

/* The realtime stop byte: acted on as soon as it arrives, outside any line. */
#define BP_STOP_BYTE 0x18

/* Pulse limits any setting or command must respect, in µs. */
#define BP_PULSE_FLOOR_US 400
#define BP_PULSE_CEIL_US 2600

/* Replies "error:N". */
enum bp_error {
    BP_OK = 0,
    BP_ERR_CRC = 1,          /* the line's CRC does not match its body */
    BP_ERR_MALFORMED = 2,    /* not "<seq> <VERB> args*CRC", or a bad byte in it */
    BP_ERR_TOO_LONG = 3,     /* more than BP_MAX_LINE bytes before the CRC */
    BP_ERR_OUT_OF_ORDER = 4, /* sequence number not ahead of the last accepted one */
    BP_ERR_UNKNOWN_VERB = 5,
    BP_ERR_BAD_ARGUMENT = 6, /* wrong count or form of arguments */
    BP_ERR_OUT_OF_RANGE = 7, /* a value outside what the setting or servo allows */
    BP_ERR_ALARM = 8,        /* motion refused until CLEAR */
    BP_ERR_I2C = 9,          /* the PCA9685 did not acknowledge */
    BP_ERR_EEPROM = 10,      /* settings could not be stored */
    BP_ERR_UNKNOWN_KEY = 11
};

/* Pushed "!alarm:N". */
enum bp_alarm {
    BP_ALARM_NONE = 0,
    BP_ALARM_WATCHDOG = 1, /* no valid command within the watchdog time */
    BP_ALARM_STOP = 2,     /* the host sent the stop byte */
    BP_ALARM_I2C = 3       /* writing the PCA9685 failed */
};

/* Command verbs. */
enum bp_verb {
    BP_VERB_PING = 1,
    BP_VERB_SET = 2,   /* SET p1 p2 p3: servo 1..3 pulses in µs, up to 2 decimals */
    BP_VERB_LEVEL = 3, /* ease to the neutral pulses */
    BP_VERB_STATUS = 4,
    BP_VERB_CLEAR = 5,    /* clear an alarm */
    BP_VERB_GET = 6,      /* GET key */
    BP_VERB_PUT = 7,      /* PUT key value (integer), in RAM until SAVE */
    BP_VERB_SAVE = 8,     /* store the settings in EEPROM */
    BP_VERB_DEFAULTS = 9, /* restore default settings in RAM */
    BP_VERB_HELLO = 10    /* start a host session: accepted whatever its sequence number */
};

#endif
