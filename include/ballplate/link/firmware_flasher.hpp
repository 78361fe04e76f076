#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "ballplate/link/serial_port.hpp"

namespace ballplate::link {

/// Flashing failed or was refused; the message says why and what to do.
class FlashError : public LinkError {
  public:
    using LinkError::LinkError;
};

/// What to flash where, with an Uno's bootloader settings by default.
struct FlashRequest {
    std::string port;
    std::string hexPath;
    unsigned baud = 115200;           ///< optiboot on an Uno; 57600 for an old Nano bootloader
    std::string avrdude = "avrdude";  ///< the program, looked up on PATH
    std::string expectedVersion;      ///< the banner's fw= after flashing; empty: not checked
    int syncAttempts = 0;             ///< avrdude's tries to reach the bootloader; 0: its own (10)
    std::chrono::milliseconds bannerWait{5000};
};

/// How far the upload is: `phase` "writing" or "verifying", `fraction` 0–1 within it.
struct FlashProgress {
    std::string phase;
    double fraction = 0.0;
};

/// What a successful flash did.
struct FlashResult {
    std::size_t bytes = 0;        ///< program bytes written
    std::string firmwareVersion;  ///< from the banner after the upload
    int protocolVersion = 0;
    double seconds = 0.0;  ///< the whole job, banner included
    std::string log;       ///< avrdude's output
};

/// The largest program an Uno holds: 32 KiB less optiboot's 512-byte boot section.
constexpr std::size_t kUnoProgramBytes = 32256;

/// The firmware version this build ships (firmware/ballplate_firmware/bp_codes.h).
std::string shippedFirmwareVersion();
/// The serial protocol version that firmware speaks.
int shippedProtocolVersion();

/// avrdude's arguments (without the program name) for `request`: ATmega328P over the Arduino
/// (STK500v1) bootloader at its baud rate, writing and verifying flash without a chip erase.
std::vector<std::string> avrdudeArguments(const FlashRequest& request);

/// Checks the hex (Intel HEX, fits an Uno), holds the port against other connections, runs
/// avrdude reporting `progress`, then opens the firmware link and checks its banner's version.
/// Throws FlashError (a port in use, a bad hex, avrdude missing or failing, no banner or the
/// wrong version) with the reason.
FlashResult flashFirmware(const FlashRequest& request,
                          const std::function<void(const FlashProgress&)>& progress = {});

}  // namespace ballplate::link
