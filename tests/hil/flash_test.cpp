// `ballplate flash` against a simulated Uno running the Uno's bootloader (optiboot, built from
// Debian's arduino-core-avr source): avrdude really uploads, the bootloader really writes the
// flash, and the new firmware really boots and announces itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../run_ballplate.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/link/intel_hex.hpp"
#include "ballplate/safety/supervised_flash.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "simulated_uno.hpp"

namespace ballplate::hil {
namespace {

using testing::Outcome;
using testing::runBallplate;

namespace fs = std::filesystem;

const std::string kShippedHex = BALLPLATE_FIRMWARE_HEX;

// The JSON a command printed after its progress lines.
nlohmann::json resultOf(const Outcome& o) {
    const auto start = o.out.find("\n{");
    return nlohmann::json::parse(start == std::string::npos ? o.out : o.out.substr(start + 1));
}

// Writes `image` as Intel HEX, 16 data bytes a record, as avr-objcopy does.
void writeHex(const fs::path& path, const link::HexImage& image) {
    std::ofstream out(path);
    auto record = [&](std::uint32_t address, std::uint8_t type, const std::uint8_t* data,
                      std::size_t n) {
        std::uint8_t sum = static_cast<std::uint8_t>(n + (address >> 8) + address + type);
        char text[16];
        std::snprintf(text, sizeof text, ":%02X%04X%02X", static_cast<unsigned>(n),
                      static_cast<unsigned>(address & 0xffff), type);
        out << text;
        for (std::size_t i = 0; i < n; ++i) {
            std::snprintf(text, sizeof text, "%02X", data[i]);
            out << text;
            sum = static_cast<std::uint8_t>(sum + data[i]);
        }
        std::snprintf(text, sizeof text, "%02X\n", static_cast<std::uint8_t>(-sum));
        out << text;
    };
    for (const auto& segment : image.segments)
        for (std::size_t at = 0; at < segment.bytes.size(); at += 16)
            record(segment.address + static_cast<std::uint32_t>(at), 0, segment.bytes.data() + at,
                   std::min<std::size_t>(16, segment.bytes.size() - at));
    record(0, 1, nullptr, 0);
}

// The shipped image with the version string it announces replaced by `version` (same length).
link::HexImage withVersion(const std::string& version) {
    link::HexImage image = link::loadIntelHex(kShippedHex);
    const std::string shipped = link::shippedFirmwareVersion();
    for (auto& segment : image.segments) {
        const std::string bytes(segment.bytes.begin(), segment.bytes.end());
        const auto at = bytes.find(shipped + '\0');
        if (at != std::string::npos) {
            std::copy(version.begin(), version.end(), segment.bytes.begin() + at);
            return image;
        }
    }
    ADD_FAILURE() << "the shipped hex does not hold its version string";
    return image;
}

class Flash : public ::testing::Test {
  protected:
    // A board with the bootloader and nothing else, as a new Uno with an erased sketch.
    SimulatedUno uno{"", BALLPLATE_OPTIBOOT_HEX};
    fs::path dir;

    // A folder of this test's own: tests of two runs, or two processes, never share one.
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "ballplate_flash_XXXXXX").string();
        ASSERT_NE(mkdtemp(pattern.data()), nullptr);
        dir = pattern;
    }
    void TearDown() override { fs::remove_all(dir); }

    // avrdude pulses DTR to reset a real Uno as it opens the port; a pty has no DTR, so the
    // simulated Uno resets on every open instead. The bootloader then listens for about a
    // second from avrdude's open, not from before ballplate started (which, on a busy machine,
    // took longer than that and left nothing answering).
    Outcome flash(const std::string& options) {
        uno.resetWhenOpened();
        return runBallplate("flash --port " + uno.portPath() + " " + options);
    }
};

TEST_F(Flash, TheShippedFirmwareGoesOnABlankUnoAndAnnouncesItsVersion) {
    const Outcome o = flash("");
    ASSERT_EQ(o.exitCode, 0) << o.out;
    const auto result = resultOf(o);
    EXPECT_EQ(result["firmware"], link::shippedFirmwareVersion());
    EXPECT_EQ(result["protocol"], 1);
    EXPECT_TRUE(result["version_checked"].get<bool>());
    // The progress an operator sees, both phases to the end.
    EXPECT_NE(o.out.find("flash: writing 0 %"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("flash: writing 100 %"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("flash: verifying 100 %"), std::string::npos) << o.out;
    // Every byte of the program is in the simulated chip's flash.
    const link::HexImage image = link::loadIntelHex(kShippedHex);
    EXPECT_EQ(result["bytes"].get<std::size_t>(), image.size());
    for (const auto& segment : image.segments) {
        EXPECT_EQ(uno.flash(segment.address, static_cast<std::uint32_t>(segment.bytes.size())),
                  segment.bytes)
            << "segment at " << segment.address;
    }
    // And it runs: the PCA9685 is driven at neutral, as after any boot.
    EXPECT_TRUE(waitOnUno(uno, 1.0, [&] { return uno.pca().pulseUs(0) > 900; }));
}

TEST_F(Flash, AnImageThatAnnouncesAnotherVersionIsReported) {
    writeHex(dir / "old.hex", withVersion("0.9.9"));
    const Outcome o = flash("--hex " + (dir / "old.hex").string() + " --expect-version " +
                            link::shippedFirmwareVersion());
    EXPECT_NE(o.exitCode, 0) << o.out;
    EXPECT_NE(o.out.find("reports firmware 0.9.9, not " + link::shippedFirmwareVersion()),
              std::string::npos)
        << o.out;
    // The upload itself happened (the check read the new banner, not an old one).
    const auto bytes = uno.flash(0, 4);
    EXPECT_NE(bytes, std::vector<std::uint8_t>(4, 0xff));
}

TEST_F(Flash, APortInUseIsRefusedAndNothingIsWritten) {
    link::SerialPort loop(uno.portPath(), 115200);  // as the window's loop holds it
    const Outcome o = flash("");
    EXPECT_NE(o.exitCode, 0) << o.out;
    EXPECT_NE(o.out.find("in use"), std::string::npos) << o.out;
    EXPECT_EQ(uno.flash(0, 64), std::vector<std::uint8_t>(64, 0xff));
}

TEST_F(Flash, AProgramTooBigForTheUnoIsRefusedBeforeAvrdudeRuns) {
    link::HexImage big;
    big.segments.push_back({0, std::vector<std::uint8_t>(link::kUnoProgramBytes + 2, 0x00)});
    writeHex(dir / "big.hex", big);
    const Outcome o = flash("--hex " + (dir / "big.hex").string());
    EXPECT_NE(o.exitCode, 0) << o.out;
    EXPECT_NE(o.out.find("over the Uno's 32256"), std::string::npos) << o.out;
    EXPECT_EQ(uno.flash(0, 64), std::vector<std::uint8_t>(64, 0xff));
}

TEST_F(Flash, NoBootloaderAnsweringIsAClearFailure) {
    // No reset before avrdude: the board sits in its erased sketch, nothing answers.
    const Outcome o = runBallplate("flash --attempts 1 --port " + uno.portPath());
    EXPECT_NE(o.exitCode, 0) << o.out;
    EXPECT_NE(o.out.find("avrdude failed"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("press the Uno's reset"), std::string::npos) << o.out;
}

// The flasher holds a seat for the whole job. The window's STOP sees it and says what the plate
// does (the bootloader cannot take a stop byte), no other seat takes the port meanwhile, and
// the stop does not cut the upload short (a half-written program leaves no firmware at all).
TEST_F(Flash, TheFlasherHoldsASeatThatStopSeesAndNoOtherSeatTakesThePort) {
    link::FlashRequest request;
    request.port = uno.portPath();
    request.hexPath = kShippedHex;
    request.expectedVersion = link::shippedFirmwareVersion();
    safety::Supervisor& supervisor = safety::Supervisor::global();
    std::vector<safety::StopOutcome> outcomes;
    std::string refusal;
    uno.resetWhenOpened();
    const safety::SupervisedFlash flashed =
        safety::flashOnSeat(request, [&](const link::FlashProgress& p) {
            if (!outcomes.empty() || p.phase != "writing" || p.fraction < 0.2)
                return;
            outcomes = supervisor.stopAll("STOP while flashing");
            try {
                supervisor.openOnPort("control loop", uno.portPath());
            } catch (const safety::PortHeld& e) {
                refusal = e.what();
            }
        });
    ASSERT_FALSE(outcomes.empty()) << "no progress came while writing";
    const auto flasher = std::find_if(outcomes.begin(), outcomes.end(),
                                      [](const auto& o) { return o.holder == "flasher"; });
    ASSERT_NE(flasher, outcomes.end());
    EXPECT_EQ(flasher->rigName, uno.portPath());
    EXPECT_FALSE(flasher->rigStopped);
    EXPECT_EQ(flasher->detail, safety::whatAStopDoesWhileFlashing());
    EXPECT_NE(refusal.find("held by the flasher"), std::string::npos) << refusal;
    EXPECT_EQ(flashed.stoppedDuring, "STOP while flashing");
    EXPECT_EQ(flashed.flash.firmwareVersion, link::shippedFirmwareVersion());
    EXPECT_EQ(supervisor.holderOf(uno.portPath()), "") << "the seat went with the flash";
    // And the new firmware starts the servos at neutral, as the stop's message says.
    EXPECT_TRUE(waitOnUno(uno, 1.0, [&] { return uno.pca().pulseUs(0) > 900; }));
}

}  // namespace
}  // namespace ballplate::hil
