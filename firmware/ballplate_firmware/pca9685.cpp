#include "pca9685.h"

#include <Arduino.h>
#include <Wire.h>

namespace {

// Register map (datasheet section 7.3).
const uint8_t kMode1 = 0x00;
const uint8_t kMode2 = 0x01;
const uint8_t kLed0OnL = 0x06;  // then ON_H, OFF_L, OFF_H; 4 registers per channel
const uint8_t kAllLedOffH = 0xFD;
const uint8_t kPreScale = 0xFE;

const uint8_t kMode1Sleep = 0x10;
const uint8_t kMode1AutoIncrement = 0x20;
const uint8_t kMode2OutDrv = 0x04;  // totem pole; OCH = 0: outputs change on STOP
const uint8_t kFullOff = 0x10;      // bit 4 of LEDn_OFF_H

uint8_t prescaleFor(uint16_t frequencyHz, uint32_t oscillatorHz) {
    // Datasheet 7.3.5: prescale = round(osc / (4096 · f)) − 1, within 3..255.
    const uint32_t divisor = 4096UL * frequencyHz;
    uint32_t value = (oscillatorHz + divisor / 2) / divisor;
    if (value < 4)
        value = 4;
    if (value > 256)
        value = 256;
    return (uint8_t)(value - 1);
}

bool finish() {
    return Wire.endTransmission() == 0 && !Wire.getWireTimeoutFlag();
}

}  // namespace

bool Pca9685::writeRegister(uint8_t reg, uint8_t value) {
    Wire.beginTransmission(address_);
    Wire.write(reg);
    Wire.write(value);
    return finish();
}

bool Pca9685::begin(uint8_t address, uint16_t frequencyHz, uint32_t oscillatorHz) {
    address_ = address;
    Wire.clearWireTimeoutFlag();
    return writeRegister(kMode2, kMode2OutDrv) && setFrequency(frequencyHz, oscillatorHz);
}

bool Pca9685::setFrequency(uint16_t frequencyHz, uint32_t oscillatorHz) {
    oscillatorHz_ = oscillatorHz;
    prescale_ = prescaleFor(frequencyHz, oscillatorHz);
    // The slow 64-bit arithmetic once here, so that each pulse costs one 32-bit division.
    const uint64_t scaled = (uint64_t)(prescale_ + 1) * 100000000ULL * 256ULL;
    centiUsPerTickQ8_ = (uint32_t)((scaled + oscillatorHz / 2) / oscillatorHz);
    if (!writeRegister(kMode1, kMode1Sleep))
        return false;  // the prescaler only takes in sleep
    if (!writeRegister(kPreScale, prescale_))
        return false;
    if (!writeRegister(kMode1, kMode1AutoIncrement))
        return false;
    delayMicroseconds(600);  // oscillator start-up, 500 µs maximum
    return true;
}

uint16_t Pca9685::ticksFor(uint32_t centiUs) const {
    // tick = (prescale + 1) / osc: ticks = centiUs / (hundredths of a µs per tick), rounded.
    // With 8 fraction bits the divisor is exact to 4e-6, far below a tick over 0..4095;
    // centiUs < 2^18, so centiUs · 256 fits 32 bits.
    if (centiUs > 400000UL)
        centiUs = 400000UL;
    uint32_t ticks = ((centiUs << 8) + centiUsPerTickQ8_ / 2) / centiUsPerTickQ8_;
    if (ticks > 4095)
        ticks = 4095;
    return (uint16_t)ticks;
}

bool Pca9685::writeTicks(const uint8_t channels[3], const uint16_t ticks[3]) {
    uint8_t low = channels[0];
    uint8_t high = channels[0];
    for (uint8_t i = 0; i < 3; ++i) {
        shadow_[channels[i]] = ticks[i];
        if (channels[i] < low)
            low = channels[i];
        if (channels[i] > high)
            high = channels[i];
    }
    Wire.beginTransmission(address_);
    Wire.write((uint8_t)(kLed0OnL + 4 * low));
    for (uint8_t ch = low; ch <= high; ++ch) {
        Wire.write((uint8_t)0);  // on at count 0
        Wire.write((uint8_t)0);
        Wire.write((uint8_t)(shadow_[ch] & 0xFF));
        Wire.write((uint8_t)(shadow_[ch] >> 8));
    }
    return finish();
}

bool Pca9685::allOff() {
    for (uint8_t ch = 0; ch < 16; ++ch)
        shadow_[ch] = 0;
    return writeRegister(kAllLedOffH, kFullOff);
}
