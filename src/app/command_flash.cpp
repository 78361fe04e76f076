#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/safety/supervised_flash.hpp"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kFlashHelp =
    R"(usage: ballplate flash --port PORT [--hex FILE] [--baud N] [--expect-version V]
                      [--attempts N] [--avrdude PROGRAM]

Puts the firmware on an Uno through its bootloader with avrdude (ATmega328P, the Arduino
programmer, 115200 baud), verifies it, then opens the link and checks the version the new
firmware announces. Refuses while the port is in use (disconnect the window's loop first).
  --hex FILE          the program (default: the firmware this build ships, and its version
                      is then expected)
  --baud N            the bootloader's baud rate (57600 for an old Nano bootloader)
  --expect-version V  the version the board must report afterwards
  --attempts N        how often avrdude tries to reach the bootloader (default its own, 10,
                      about a minute on a silent port)
  --avrdude PROGRAM   the avrdude to run (default: avrdude on PATH)
Progress goes to stderr, the result as JSON to stdout; a failure exits non-zero.
)";

}  // namespace

int runFlashCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv, 2)) {
        std::cout << kFlashHelp;
        return 0;
    }
    CliArgs args;
    args.option("--port", 1)
        .option("--hex", 1)
        .option("--baud", 1)
        .option("--expect-version", 1)
        .option("--attempts", 1)
        .option("--avrdude", 1);
    args.parse(argc, argv, 2);
    link::FlashRequest request;
    request.port = args.values("--port").front();
    request.hexPath = args.text("--hex", config::findDataFile(config::kShippedFirmwareHex));
    if (args.has("--baud"))
        request.baud = static_cast<unsigned>(args.wholeIn("--baud", 1200, 2000000));
    if (args.has("--attempts"))
        request.syncAttempts = static_cast<int>(args.wholeIn("--attempts", 1, 100));
    request.avrdude = args.text("--avrdude", "avrdude");
    request.expectedVersion =
        args.text("--expect-version", args.has("--hex") ? "" : link::shippedFirmwareVersion());
    int shownPercent = -1;
    std::string shownPhase;
    const safety::SupervisedFlash supervised =
        safety::flashOnSeat(request, [&](const link::FlashProgress& p) {
            const int percent = static_cast<int>(std::floor(p.fraction * 10)) * 10;
            if (p.phase != shownPhase || percent != shownPercent) {
                std::cerr << "flash: " << p.phase << " " << percent << " %\n";
                shownPhase = p.phase;
                shownPercent = percent;
            }
        });
    const link::FlashResult& result = supervised.flash;
    nlohmann::ordered_json out;
    out["port"] = request.port;
    out["hex"] = request.hexPath;
    out["bytes"] = result.bytes;
    out["firmware"] = result.firmwareVersion;
    out["protocol"] = result.protocolVersion;
    out["version_checked"] = !request.expectedVersion.empty();
    out["seconds"] = std::round(result.seconds * 100) / 100;
    std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace ballplate::app
