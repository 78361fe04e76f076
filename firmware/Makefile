# Builds the ballplate firmware for an Arduino Uno (ATmega328P, 16 MHz) with Debian's avr-gcc
# and Arduino core, without the IDE:   make [BUILD=dir]   →   $(BUILD)/ballplate_firmware.hex
# and flashes it through the Uno's bootloader:   make upload PORT=/dev/ttyACM0
ARDUINO_DIR ?= /usr/share/arduino/hardware/arduino/avr
BUILD ?= build
SKETCH := ballplate_firmware

CORE := $(ARDUINO_DIR)/cores/arduino
VARIANT := $(ARDUINO_DIR)/variants/standard
WIRE := $(ARDUINO_DIR)/libraries/Wire/src

MCU := atmega328p
# DECIMAL_DIG: Debian's avr-gcc does not define it, which the Arduino core's headers need.
DEFINES := -DF_CPU=16000000L -DARDUINO=10807 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR \
           -DDECIMAL_DIG=__DECIMAL_DIG__
INCLUDES := -I$(CORE) -I$(VARIANT) -I$(WIRE) -I$(WIRE)/utility -I$(SKETCH)
COMMON := -mmcu=$(MCU) -Os -g -Wall -ffunction-sections -fdata-sections -flto $(DEFINES) $(INCLUDES)
CFLAGS := $(COMMON) -std=gnu11
CXXFLAGS := $(COMMON) -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -fpermissive
LDFLAGS := -mmcu=$(MCU) -O2 -flto -Wl,--gc-sections

CORE_SOURCES := $(wildcard $(CORE)/*.c $(CORE)/*.cpp $(CORE)/*.S) \
                $(WIRE)/Wire.cpp $(WIRE)/utility/twi.c
SKETCH_SOURCES := $(wildcard $(SKETCH)/*.c $(SKETCH)/*.cpp)
OBJECTS := $(patsubst %,$(BUILD)/core/%.o,$(notdir $(CORE_SOURCES))) \
           $(patsubst %,$(BUILD)/sketch/%.o,$(notdir $(SKETCH_SOURCES))) \
           $(BUILD)/sketch/$(SKETCH).ino.o

vpath %.c $(CORE) $(WIRE) $(WIRE)/utility $(SKETCH)
vpath %.cpp $(CORE) $(WIRE) $(SKETCH)
vpath %.S $(CORE)

PORT ?= /dev/ttyACM0
PROGRAMMER ?= arduino
# The Uno's optiboot: the "arduino" (STK500v1) protocol at 115200 baud; -D keeps the chip
# erase to the pages written, as the bootloader does.
AVRDUDE_FLAGS := -p $(MCU) -c $(PROGRAMMER) -b 115200 -D

.PHONY: all size clean upload
all: $(BUILD)/$(SKETCH).hex size

$(BUILD)/core/%.c.o: %.c | $(BUILD)/core
	avr-gcc $(CFLAGS) -c $< -o $@
$(BUILD)/core/%.cpp.o: %.cpp | $(BUILD)/core
	avr-g++ $(CXXFLAGS) -c $< -o $@
$(BUILD)/core/%.S.o: %.S | $(BUILD)/core
	avr-gcc $(COMMON) -x assembler-with-cpp -c $< -o $@
# The sketch's own code is on the command path: optimise it for speed (-O2 after -Os wins).
$(BUILD)/sketch/%.c.o: %.c $(wildcard $(SKETCH)/*.h) | $(BUILD)/sketch
	avr-gcc $(CFLAGS) -O2 -Wextra -c $< -o $@
$(BUILD)/sketch/%.cpp.o: %.cpp $(wildcard $(SKETCH)/*.h) | $(BUILD)/sketch
	avr-g++ $(CXXFLAGS) -O2 -Wextra -c $< -o $@
# The IDE adds Arduino.h in front of a sketch; do the same.
$(BUILD)/sketch/$(SKETCH).ino.o: $(SKETCH)/$(SKETCH).ino $(wildcard $(SKETCH)/*.h) | $(BUILD)/sketch
	avr-g++ $(CXXFLAGS) -x c++ -include Arduino.h -c $< -o $@

$(BUILD)/$(SKETCH).elf: $(OBJECTS)
	avr-gcc $(LDFLAGS) $^ -o $@ -lm
$(BUILD)/$(SKETCH).hex: $(BUILD)/$(SKETCH).elf
	avr-objcopy -O ihex -R .eeprom $< $@

# Flash (text + data) and static RAM (data + bss) of the ATmega328P's 32 KiB and 2 KiB.
size: $(BUILD)/$(SKETCH).elf
	@avr-size $< | awk 'NR == 2 { printf "firmware: flash %d of 32256 bytes, static RAM %d of 2048 bytes\n", $$1 + $$2, $$2 + $$3 }'

$(BUILD)/core $(BUILD)/sketch:
	mkdir -p $@

upload: $(BUILD)/$(SKETCH).hex
	avrdude $(AVRDUDE_FLAGS) -P $(PORT) -U flash:w:$<:i

clean:
	rm -rf $(BUILD)
