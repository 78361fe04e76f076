// ballplate firmware for an Arduino Uno driving three servos through a PCA9685.
// Protocol: firmware/PROTOCOL.md. Opens and builds as is in the Arduino IDE; `make` in
// firmware/ builds it with Debian's avr-gcc and Arduino core.
// Wire is named here too: older IDEs find libraries only from the sketch's own includes.
#include <Wire.h>

#include "firmware.h"

Firmware firmware;

void setup() { firmware.begin(); }

void loop() { firmware.poll(); }
