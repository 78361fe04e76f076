#include "firmware.h"

#include <Arduino.h>
#include <Wire.h>
#include <stdio.h>
#include <string.h>

namespace {

const uint8_t kPcaAddress = 0x40;
const uint32_t kBaud = 115200;
const uint16_t kEaseStepMs = 10;
const uint32_t kEaseCentiUsPerStep = 1000;  // 10 µs per 10 ms: about 90° of servo per second

}  // namespace

void Firmware::begin() {
    const uint8_t resetCause = MCUSR;
    MCUSR = 0;
    Serial.begin(kBaud);
    Wire.begin();
    Wire.setClock(400000);
    Wire.setWireTimeout(3000, true);  // a hung bus is reported, never waited on forever
    bp_line_reset(&line_);

    const SettingsLoad loaded = settingsLoad(settings_);
    char text[BP_MAX_REPLY];
    snprintf(text, sizeof(text), "!boot fw=%s proto=%d reset=%02X", BP_FIRMWARE_VERSION,
             BP_PROTOCOL_VERSION, resetCause);
    // A reset can cut a reply short mid-line: end whatever the host holds of it first, so the
    // banner arrives as a line of its own and the host sees the restart.
    Serial.write('\n');
    reply(text);
    if (loaded != SETTINGS_LOADED) {
        reply(loaded == SETTINGS_OLD_VERSION ? "!settings:defaults reason=version"
                                             : "!settings:defaults reason=crc");
    }
    const bool ok = pwm_.begin(kPcaAddress, settings_.pwmHz, settings_.oscillatorHz);
    if (!ok) {
        raiseAlarm(BP_ALARM_I2C);
        return;
    }
    if (settings_.bootMode == 0) {
        uint32_t neutral[3];
        for (uint8_t i = 0; i < 3; ++i)
            neutral[i] = 100UL * settings_.servo[i].neutralUs;
        if (!output(neutral))
            raiseAlarm(BP_ALARM_I2C);
    } else {
        pwm_.allOff();
    }
}

void Firmware::poll() {
    while (Serial.available() > 0) {
        const bp_feed_result result = bp_line_feed(&line_, (uint8_t)Serial.read());
        if (result == BP_FEED_LINE) {
            lineDoneUs_ = micros();
            handleLine();
        } else if (result == BP_FEED_TOO_LONG || result == BP_FEED_MALFORMED) {
            ++badLines_;
            replyError(result == BP_FEED_TOO_LONG ? BP_ERR_TOO_LONG : BP_ERR_MALFORMED, 0, 0);
        } else if (result == BP_FEED_STOP) {
            raiseAlarm(BP_ALARM_STOP);
        }
    }
    const uint32_t now = millis();
    if (state_ == STATE_RUN && watchdogArmed_ && now - lastValidMs_ > settings_.watchdogMs) {
        raiseAlarm(BP_ALARM_WATCHDOG);
    }
    if (easing_ && now - lastEaseMs_ >= kEaseStepMs) {
        lastEaseMs_ = now;
        ease();
    }
}

void Firmware::handleLine() {
    bp_command command;
    uint8_t seqKnown = 0;
    const uint8_t status = bp_parse_buffered(&line_, &command, &seqKnown);
    if (status != BP_OK) {
        ++badLines_;
        replyError(status, seqKnown, command.seq);
        return;
    }
    // HELLO starts a new host session, whose numbering then becomes the reference.
    if (haveSeq_ && command.verb != BP_VERB_HELLO && !bp_seq_is_newer(lastSeq_, command.seq)) {
        ++badLines_;
        replyError(BP_ERR_OUT_OF_ORDER, 1, command.seq);
        return;
    }
    haveSeq_ = true;
    lastSeq_ = command.seq;
    lastValidMs_ = millis();
    execute(command);
}

void Firmware::execute(const bp_command& c) {
    char text[BP_MAX_REPLY];
    const bool moving = c.verb == BP_VERB_SET || c.verb == BP_VERB_LEVEL;
    if (moving && state_ == STATE_ALARM) {
        replyError(BP_ERR_ALARM, 1, c.seq);
        return;
    }
    switch (c.verb) {
        case BP_VERB_SET: {
            uint32_t pulses[3];
            uint8_t clamped = 0;
            for (uint8_t i = 0; i < 3; ++i)
                pulses[i] = physicalCentiUs(i, c.values[i], &clamped);
            easing_ = false;
            if (!output(pulses)) {
                replyError(BP_ERR_I2C, 1, c.seq);
                raiseAlarm(BP_ALARM_I2C);
                return;
            }
            setProcessUs_ = (uint16_t)(micros() - lineDoneUs_);
            state_ = STATE_RUN;
            watchdogArmed_ = true;
            if (clamped) {
                snprintf(text, sizeof(text), "clamped=%u", clamped);
                replyOk(c.seq, text);
            } else {
                replyOk(c.seq, nullptr);
            }
            return;
        }
        case BP_VERB_LEVEL:
            state_ = STATE_RUN;
            watchdogArmed_ = false;
            startEasingToNeutral();
            replyOk(c.seq, nullptr);
            return;
        case BP_VERB_STATUS: {
            static const char* const kStates[] = {"boot", "run", "alarm"};
            snprintf(text, sizeof(text), "st=%s al=%u p=%lu,%lu,%lu up=%lu bad=%u ps=%u proc=%u",
                     kStates[state_], alarm_, pulseCentiUs_[0], pulseCentiUs_[1], pulseCentiUs_[2],
                     millis(), badLines_, pwm_.prescale(), setProcessUs_);
            replyOk(c.seq, text);
            return;
        }
        case BP_VERB_CLEAR:
            if (state_ == STATE_ALARM)
                state_ = STATE_RUN;
            alarm_ = BP_ALARM_NONE;
            watchdogArmed_ = false;
            replyOk(c.seq, nullptr);
            return;
        case BP_VERB_GET: {
            int32_t value = 0;
            const uint8_t status = settingsGet(settings_, c.key, &value);
            if (status != BP_OK) {
                replyError(status, 1, c.seq);
                return;
            }
            snprintf(text, sizeof(text), "%s=%ld", c.key, (long)value);
            replyOk(c.seq, text);
            return;
        }
        case BP_VERB_PUT: {
            const uint16_t oldHz = settings_.pwmHz;
            const uint32_t oldOsc = settings_.oscillatorHz;
            const uint8_t status = settingsPut(settings_, c.key, c.values[0]);
            if (status != BP_OK) {
                replyError(status, 1, c.seq);
                return;
            }
            if ((settings_.pwmHz != oldHz || settings_.oscillatorHz != oldOsc) &&
                !(pwm_.setFrequency(settings_.pwmHz, settings_.oscillatorHz) &&
                  output(pulseCentiUs_))) {
                replyError(BP_ERR_I2C, 1, c.seq);
                raiseAlarm(BP_ALARM_I2C);
                return;
            }
            replyOk(c.seq, nullptr);
            return;
        }
        case BP_VERB_SAVE:
            if (settingsSave(settings_)) {
                replyOk(c.seq, nullptr);
            } else {
                replyError(BP_ERR_EEPROM, 1, c.seq);
            }
            return;
        case BP_VERB_DEFAULTS:
            settingsDefaults(settings_);
            // Setting the frequency sleeps the PCA9685, which stops every output until its
            // registers are written again: write the held pulses back (on the default channels).
            if (!(pwm_.setFrequency(settings_.pwmHz, settings_.oscillatorHz) &&
                  (!powered_ || output(pulseCentiUs_)))) {
                replyError(BP_ERR_I2C, 1, c.seq);
                raiseAlarm(BP_ALARM_I2C);
                return;
            }
            replyOk(c.seq, nullptr);
            return;
        case BP_VERB_HELLO:
            snprintf(text, sizeof(text), "fw=%s proto=%d", BP_FIRMWARE_VERSION,
                     BP_PROTOCOL_VERSION);
            replyOk(c.seq, text);
            return;
        default:  // BP_VERB_PING
            replyOk(c.seq, nullptr);
            return;
    }
}

uint32_t Firmware::physicalCentiUs(uint8_t servo, int32_t logical, uint8_t* clamped) const {
    const ServoSettings& s = settings_.servo[servo];
    const int32_t neutral = 100L * s.neutralUs;
    int32_t value = neutral + s.direction * (logical - neutral) + 100L * s.trimUs;
    if (value < 100L * s.minUs) {
        value = 100L * s.minUs;
        *clamped |= (uint8_t)(1 << servo);
    }
    if (value > 100L * s.maxUs) {
        value = 100L * s.maxUs;
        *clamped |= (uint8_t)(1 << servo);
    }
    return (uint32_t)value;
}

bool Firmware::output(const uint32_t centiUs[3]) {
    uint8_t channels[3];
    uint16_t ticks[3];
    for (uint8_t i = 0; i < 3; ++i) {
        channels[i] = settings_.servo[i].channel;
        ticks[i] = pwm_.ticksFor(centiUs[i]);
    }
    if (!pwm_.writeTicks(channels, ticks))
        return false;
    for (uint8_t i = 0; i < 3; ++i)
        pulseCentiUs_[i] = centiUs[i];
    powered_ = true;
    return true;
}

void Firmware::startEasingToNeutral() {
    easing_ = true;
    lastEaseMs_ = millis();
    if (!powered_) {  // unpowered servos have no position to ease from: go straight there
        uint32_t neutral[3];
        for (uint8_t i = 0; i < 3; ++i)
            neutral[i] = 100UL * settings_.servo[i].neutralUs;
        output(neutral);
    }
    ease();  // the first step at once: the plate starts back the moment the alarm is raised
}

void Firmware::ease() {
    uint32_t next[3];
    bool arrived = true;
    for (uint8_t i = 0; i < 3; ++i) {
        const uint32_t target = 100UL * settings_.servo[i].neutralUs;
        const uint32_t now = pulseCentiUs_[i];
        if (now + kEaseCentiUsPerStep < target) {
            next[i] = now + kEaseCentiUsPerStep;
            arrived = false;
        } else if (now > target + kEaseCentiUsPerStep) {
            next[i] = now - kEaseCentiUsPerStep;
            arrived = false;
        } else {
            next[i] = target;
        }
    }
    if (!output(next)) {
        easing_ = false;
        if (alarm_ != BP_ALARM_I2C)
            raiseAlarm(BP_ALARM_I2C);
        return;
    }
    if (arrived)
        easing_ = false;
}

void Firmware::raiseAlarm(uint8_t code) {
    state_ = STATE_ALARM;
    alarm_ = code;
    watchdogArmed_ = false;
    char text[24];
    snprintf(text, sizeof(text), "!alarm:%u", code);
    reply(text);
    if (code != BP_ALARM_I2C)
        startEasingToNeutral();
}

void Firmware::reply(const char* text) {
    char line[BP_MAX_REPLY + 8];
    uint8_t n = (uint8_t)strlen(text);
    if (n > BP_MAX_REPLY - 7)
        n = BP_MAX_REPLY - 7;
    memcpy(line, text, n);
    n = bp_seal_line(line, n);
    Serial.write((const uint8_t*)line, n);
}

void Firmware::replyOk(uint16_t seq, const char* payload) {
    char text[BP_MAX_REPLY];
    if (payload) {
        snprintf(text, sizeof(text), "ok %u %s", seq, payload);
    } else {
        snprintf(text, sizeof(text), "ok %u", seq);
    }
    reply(text);
}

void Firmware::replyError(uint8_t code, uint8_t hasSeq, uint16_t seq) {
    // An error for an unnumbered line answers no command the host could be waiting for; when
    // the transmit buffer is full, waiting to send it would let noise crowd out real commands.
    const uint8_t kErrorReplyBytes = 16;
    if (!hasSeq && Serial.availableForWrite() < kErrorReplyBytes)
        return;
    char text[24];
    if (hasSeq) {
        snprintf(text, sizeof(text), "error:%u %u", code, seq);
    } else {
        snprintf(text, sizeof(text), "error:%u -", code);
    }
    reply(text);
}
