// The host side of the link against what a wire can bring: floods without newlines, and
// commands the firmware could not take whole.
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <string>

#include "ballplate/link/firmware_link.hpp"
#include "simulated_uno.hpp"

namespace ballplate::hil {
namespace {

using namespace std::chrono_literals;

// A pseudo-terminal: the test writes to `master`, the port under test opens the other end.
struct Pty {
    int master = -1;
    int slave = -1;
    std::string path;
    Pty() {
        char name[128];
        if (openpty(&master, &slave, name, nullptr, nullptr) == 0)
            path = name;
    }
    ~Pty() {
        close(master);
        close(slave);
    }
};

// 4 KiB of noise with no newline cannot grow the receive buffer without end: it is dropped as
// one bad (empty) line, and the next real line still comes through.
TEST(LinkRobustness, AFloodWithoutNewlinesIsDroppedNotBuffered) {
    Pty pty;
    ASSERT_FALSE(pty.path.empty());
    link::SerialPort port(pty.path, 115200);
    const std::string noise(4096, 'x');
    ASSERT_EQ(write(pty.master, noise.data(), noise.size()), static_cast<ssize_t>(noise.size()));
    std::optional<std::string> line;
    for (int k = 0; k < 20 && !(line && line->empty()); ++k)
        line = port.readLine(100ms);
    ASSERT_TRUE(line.has_value());
    EXPECT_TRUE(line->empty());  // the drop, reported as a line no parser takes
    const std::string real = "ok 1 fw=1.0.0\n";
    ASSERT_EQ(write(pty.master, real.data(), real.size()), static_cast<ssize_t>(real.size()));
    std::optional<std::string> next;
    for (int k = 0; k < 20 && !(next && !next->empty()); ++k)
        next = port.readLine(100ms);
    ASSERT_TRUE(next.has_value());
    EXPECT_EQ(next->substr(next->size() - 13), "ok 1 fw=1.0.0");
}

// A body longer than the firmware's 63 bytes is refused before it is sent (cut short, it
// would be another command), and the link carries on.
TEST(LinkRobustness, ACommandTooLongForTheFirmwareIsRefused) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    link::FirmwareLink firmware(uno.portPath(), 1000ms);
    EXPECT_THROW(firmware.request("PUT " + std::string(70, 'k') + " 1"), link::LinkError);
    EXPECT_TRUE(firmware.request("PING").ok);
}

}  // namespace
}  // namespace ballplate::hil
