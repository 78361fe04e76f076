// The ballplate firmware's state machine: commands in, pulses out, watchdog and alarms.
#ifndef BP_FIRMWARE_H
#define BP_FIRMWARE_H

#include <stdint.h>

#include "bp_protocol.h"
#include "pca9685.h"
#include "settings.h"

class Firmware {
  public:
    // Loads settings, starts the PCA9685 with the servos at neutral (or off), sends the banner.
    void begin();
    // Reads serial input, runs the watchdog and the easing; call as often as possible.
    void poll();

  private:
    enum State : uint8_t { STATE_BOOT, STATE_RUN, STATE_ALARM };

    void handleLine();
    void execute(const bp_command& c);
    void reply(const char* text);
    void replyOk(uint16_t seq, const char* payload);
    void replyError(uint8_t code, uint8_t hasSeq, uint16_t seq);
    void raiseAlarm(uint8_t code);
    bool output(const uint32_t centiUs[3]);
    void startEasingToNeutral();
    void ease();
    uint32_t physicalCentiUs(uint8_t servo, int32_t logicalCentiUs, uint8_t* clamped) const;

    Settings settings_;
    Pca9685 pwm_;
    bp_line_buffer line_;
    State state_ = STATE_BOOT;
    uint8_t alarm_ = 0;
    bool powered_ = false;        // pulses are being output
    bool watchdogArmed_ = false;  // a SET arrived; silence from now on is an alarm
    bool easing_ = false;
    bool haveSeq_ = false;
    uint16_t lastSeq_ = 0;
    uint32_t lastValidMs_ = 0;
    uint32_t lastEaseMs_ = 0;
    uint32_t pulseCentiUs_[3] = {0, 0, 0};  // what the PCA9685 outputs now (physical)
    uint16_t badLines_ = 0;
    uint32_t lineDoneUs_ = 0;    // micros() when the current line's newline was read
    uint16_t setProcessUs_ = 0;  // newline to PCA9685 written, for the last SET
};

#endif
