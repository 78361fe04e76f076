// Intel HEX as the flasher checks it before avrdude runs, and avrdude's command line.
#include "ballplate/link/intel_hex.hpp"

#include <gtest/gtest.h>

#include "ballplate/link/firmware_flasher.hpp"

namespace ballplate::link {
namespace {

TEST(IntelHex, DataRecordsMergeAndStartAddressesCarryNothing) {
    // Two touching records, an extended segment address, and optiboot's start-address record.
    const HexImage image = parseIntelHex(
        ":020000000C945E\n"
        ":0200020062009A\r\n"
        ":020000021000EC\n"
        ":01000000AA55\n"
        ":0400000300007E007B\n"
        ":00000001FF\n",
        "t.hex");
    ASSERT_EQ(image.segments.size(), 2u);
    EXPECT_EQ(image.segments[0].address, 0u);
    EXPECT_EQ(image.segments[0].bytes, (std::vector<std::uint8_t>{0x0C, 0x94, 0x62, 0x00}));
    EXPECT_EQ(image.segments[1].address, 0x10000u);
    EXPECT_EQ(image.size(), 5u);
    EXPECT_EQ(image.end(), 0x10001u);
}

void expectRefused(const std::string& text, const std::string& words) {
    try {
        parseIntelHex(text, "f.hex");
        ADD_FAILURE() << "accepted: " << text;
    } catch (const HexError& e) {
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
}

TEST(IntelHex, DamageIsNamedWithItsLine) {
    expectRefused(":020000000C945F\n:00000001FF\n", "f.hex:1: checksum mismatch");
    expectRefused(":020000000C94\n:00000001FF\n", "f.hex:1: the record's length says 2 bytes");
    expectRefused("020000000C945E\n:00000001FF\n", "f.hex:1: not an Intel HEX record");
    expectRefused(":020000000C9X5E\n:00000001FF\n", "f.hex:1: a character that is not a hex");
    expectRefused(":020000000C945E\n", "no end record");
    expectRefused(":00000001FF\n:020000000C945E\n", "f.hex:2: a record after the end");
    expectRefused(":00000006FA\n:00000001FF\n", "unknown record type 6");
}

TEST(IntelHex, AMissingFileIsNamed) {
    EXPECT_THROW(loadIntelHex("/nonexistent/firmware.hex"), HexError);
}

TEST(Flasher, AvrdudeIsAskedForAnUnoThroughItsBootloader) {
    FlashRequest request;
    request.port = "/dev/ttyACM0";
    request.hexPath = "/usr/share/ballplate/firmware/ballplate_firmware.hex";
    EXPECT_EQ(avrdudeArguments(request),
              (std::vector<std::string>{"-p", "atmega328p", "-c", "arduino", "-P", "/dev/ttyACM0",
                                        "-b", "115200", "-D", "-U",
                                        "flash:w:/usr/share/ballplate/firmware/"
                                        "ballplate_firmware.hex:i"}));
    request.baud = 57600;
    request.syncAttempts = 2;
    const auto args = avrdudeArguments(request);
    EXPECT_EQ(args[7], "57600");
    EXPECT_EQ(args[args.size() - 2], "-x");
    EXPECT_EQ(args.back(), "attempts=2");
}

TEST(Flasher, AMissingAvrdudeIsNamedWithItsPackage) {
    FlashRequest request;
    request.port = "/dev/null";  // lockable, and never written: avrdude is not found first
    request.hexPath = BALLPLATE_SOURCE_DIR "/tests/protocol/minimal.hex";
    request.avrdude = "/nonexistent/avrdude";
    try {
        flashFirmware(request);
        ADD_FAILURE() << "flashed without avrdude";
    } catch (const FlashError& e) {
        EXPECT_NE(std::string(e.what()).find("apt install avrdude"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ballplate::link
