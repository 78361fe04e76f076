// PCA9685 16-channel PWM driver, by its registers (NXP PCA9685 datasheet rev. 4).
#ifndef BP_PCA9685_H
#define BP_PCA9685_H

#include <stdint.h>

class Pca9685 {
  public:
    // Wakes the chip at `address`, sets totem-pole outputs that change on the I2C STOP, and the
    // PWM frequency. False if the chip did not acknowledge.
    bool begin(uint8_t address, uint16_t frequencyHz, uint32_t oscillatorHz);
    // Reprograms the prescaler (the chip must sleep for that). False on an I2C error.
    bool setFrequency(uint16_t frequencyHz, uint32_t oscillatorHz);
    // Writes three channels' on-times in one I2C transaction, so all change at its STOP.
    // Channels must lie within 7 of each other (the Wire buffer holds 32 bytes).
    bool writeTicks(const uint8_t channels[3], const uint16_t ticks[3]);
    // Stops all pulses (servos go limp).
    bool allOff();
    // The on-time in ticks nearest to a pulse of `centiUs` hundredths of a µs.
    uint16_t ticksFor(uint32_t centiUs) const;
    uint8_t prescale() const { return prescale_; }

  private:
    bool writeRegister(uint8_t reg, uint8_t value);

    uint8_t address_ = 0x40;
    uint8_t prescale_ = 121;
    uint32_t oscillatorHz_ = 25000000UL;
    uint32_t centiUsPerTickQ8_ = 124928;  // hundredths of a µs per tick, times 256
    uint16_t shadow_[16] = {0};  // last on-time per channel, to rewrite channels in a burst gap
};

#endif
