#include "simulated_uno.hpp"

#include <poll.h>
#include <sys/inotify.h>

#include "ballplate/link/intel_hex.hpp"

#include <fcntl.h>
#include <pty.h>
#include <simavr/avr_eeprom.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace ballplate::hil {
namespace {

constexpr double kClockHz = 16e6;
// One 8N1 character at 115200 baud is 10 bit times: the wire cannot deliver bytes faster.
constexpr std::uint64_t kCyclesPerByte = static_cast<std::uint64_t>(kClockHz * 10 / 115200);
constexpr int kEepromSize = 1024;
// Below this the ATmega328P's data space holds its registers and I/O. A stack that runs down
// there (an erased chip running through 0xFFFF words, a runaway recursion) next wraps to
// 0xFFFF, and simavr 1.6 then writes far past its data array after reporting the bad address:
// the harness stops the chip first.
constexpr std::uint16_t kFirstRamAddress = 0x100;

void makeRaw(int fd) {
    termios t{};
    tcgetattr(fd, &t);
    cfmakeraw(&t);
    cfsetispeed(&t, B115200);
    cfsetospeed(&t, B115200);
    tcsetattr(fd, TCSANOW, &t);
}

}  // namespace

SimulatedUno::SimulatedUno(const std::string& elfPath, const std::string& bootloaderHex)
    : elfPath_(elfPath), bootloaderHex_(bootloaderHex) {
    char name[256] = {0};
    if (openpty(&master_, &slave_, name, nullptr, nullptr) != 0) {
        throw std::runtime_error("cannot open a pseudo-terminal");
    }
    makeRaw(slave_);  // the harness keeps the slave open so a host may close and reopen it
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
    portPath_ = name;
    boot(nullptr);
    thread_ = std::thread([this] { run(); });
}

SimulatedUno::~SimulatedUno() {
    stop_ = true;
    if (openWatch_.joinable())
        openWatch_.join();
    if (inotify_ >= 0)
        close(inotify_);
    if (thread_.joinable())
        thread_.join();
    if (avr_)
        terminate();
    close(master_);
    close(slave_);
}

// What the harness listens to on the UART: the bytes out, and the flow control (XON/XOFF).
const SimulatedUno::UartHook SimulatedUno::kUartHooks[3] = {
    {UART_IRQ_OUTPUT, &SimulatedUno::onUartOutput},
    {UART_IRQ_OUT_XON, &SimulatedUno::onXon},
    {UART_IRQ_OUT_XOFF, &SimulatedUno::onXoff}};

void SimulatedUno::terminate() {
    pca_->detach();
    for (const UartHook& hook : kUartHooks)
        avr_irq_unregister_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), hook.irq),
                                  hook.notify, this);
    avr_terminate(avr_);  // frees the MCU's memories and I/O, but not the MCU itself
    std::free(avr_);
    avr_ = nullptr;
}

void SimulatedUno::loadBootloader() {
    // Our own reader: simavr's refuses the start-address record Arduino's bootloaders carry.
    const link::HexImage image = link::loadIntelHex(bootloaderHex_);
    if (image.segments.empty() || image.end() > avr_->flashend + 1u)
        throw std::runtime_error(bootloaderHex_ + ": empty or beyond the flash");
    std::uint32_t start = avr_->flashend;
    for (const link::HexSegment& segment : image.segments) {
        std::memcpy(avr_->flash + segment.address, segment.bytes.data(), segment.bytes.size());
        start = std::min(start, segment.address);
    }
    avr_->reset_pc = start;
    avr_->pc = start;
    avr_->codeend = avr_->flashend;
}

void SimulatedUno::boot(const std::vector<std::uint8_t>* eeprom) {
    elf_firmware_t firmware{};
    if (!elfPath_.empty() && elf_read_firmware(elfPath_.c_str(), &firmware) != 0) {
        throw std::runtime_error("cannot read firmware " + elfPath_);
    }
    avr_ = avr_make_mcu_by_name("atmega328p");
    if (!avr_)
        throw std::runtime_error("simavr has no atmega328p");
    avr_init(avr_);
    avr_->log = 0;
    std::memset(avr_->flash, 0xff, avr_->flashend + 1);  // erased, as a new chip's flash
    if (!elfPath_.empty())
        avr_load_firmware(avr_, &firmware);
    if (!bootloaderHex_.empty())
        loadBootloader();
    // avr_load_firmware copies the image into the MCU; the buffers elf_read_firmware
    // allocated are ours to free.
    std::free(firmware.flash);
    std::free(firmware.eeprom);
    std::free(firmware.fuse);
    std::free(firmware.lockbits);
    for (std::uint32_t i = 0; i < firmware.symbolcount; ++i)
        std::free(firmware.symbol[i]);  // each a malloc of its own (address and inline name)
    std::free(firmware.symbol);
    avr_->frequency = static_cast<std::uint32_t>(kClockHz);
    if (eeprom) {
        avr_eeprom_desc_t desc{const_cast<std::uint8_t*>(eeprom->data()), 0,
                               static_cast<std::uint32_t>(eeprom->size())};
        avr_ioctl(avr_, AVR_IOCTL_EEPROM_SET, &desc);
    }
    pca_ = std::make_unique<Pca9685Model>();
    pca_->attach(avr_);
    // Buffer UART bytes here rather than in simavr's stdio printer. And no sleep on each poll
    // of an idle UART: the run loop holds simavr to the wall clock itself, and that sleep made
    // a polling bootloader run at a few per cent of real time, holding the MCU so long that a
    // reset asked for at a port's open came after the host's first bytes.
    std::uint32_t flags = 0;
    avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    for (const UartHook& hook : kUartHooks)
        avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), hook.irq),
                                hook.notify, this);
    xon_ = false;
    avr_cycle_timer_register(avr_, kCyclesPerByte, &SimulatedUno::feedByte, this);
}

std::uint64_t SimulatedUno::feedByte(avr_t* avr, std::uint64_t when, void* param) {
    auto* self = static_cast<SimulatedUno*>(param);
    if (!self->rxConnected_)
        self->input_.clear();
    if (self->xon_ && !self->input_.empty()) {
        const std::uint8_t byte = self->input_.front();
        avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT), byte);
        self->input_.pop_front();
        self->lastRxCycle_ = self->cycleOffset_ + avr->cycle;
        if (byte == kStopByte)
            self->stopByteCycle_ = self->lastRxCycle_.load();
    }
    return when + kCyclesPerByte;
}

void SimulatedUno::onUartOutput(avr_irq_t*, std::uint32_t value, void* param) {
    auto* self = static_cast<SimulatedUno*>(param);
    const auto byte = static_cast<std::uint8_t>(value);
    if (byte != '\n' && self->resetOnOutput_.exchange(false))
        self->resetDue_ = true;  // not here: the MCU is mid-instruction
    // A host that is not reading loses bytes, as with a real USB serial buffer overflowing.
    (void)!write(self->master_, &byte, 1);
}

void SimulatedUno::onXon(avr_irq_t*, std::uint32_t, void* self) {
    static_cast<SimulatedUno*>(self)->xon_ = true;
}

void SimulatedUno::onXoff(avr_irq_t*, std::uint32_t, void* self) {
    static_cast<SimulatedUno*>(self)->xon_ = false;
}

void SimulatedUno::pumpInput() {
    std::uint8_t buffer[256];
    const ssize_t n = read(master_, buffer, sizeof buffer);
    for (ssize_t i = 0; i < n; ++i)
        input_.push_back(buffer[i]);  // fed at baud rate
}

void SimulatedUno::run() {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    while (!stop_) {
        {
            std::lock_guard<std::mutex> lock(avrMutex_);
            for (int i = 0; i < 2000 && !resetDue_; ++i) {
                const int state = avr_run(avr_);
                const bool stackLeftRam = stackPointer() < kFirstRamAddress;
                if (state == cpu_Done || state == cpu_Crashed || stackLeftRam) {
                    // A crashed firmware is a finding: say so, with where it was.
                    std::fprintf(stderr, "simulated Uno: firmware %s at pc 0x%04x, t = %.3f s\n",
                                 stackLeftRam           ? "ran its stack out of RAM"
                                 : state == cpu_Crashed ? "crashed"
                                                        : "stopped",
                                 static_cast<unsigned>(avr_->pc), timeS());
                    crashed_ = true;
                    stop_ = true;
                    break;
                }
            }
            // A reset from inside the MCU (a bootloader's watchdog) clears simavr's cycle
            // timers, as reset() does: the wire from the host must keep delivering.
            if (!crashed_ && avr_cycle_timer_status(avr_, &SimulatedUno::feedByte, this) == 0)
                avr_cycle_timer_register(avr_, kCyclesPerByte, &SimulatedUno::feedByte, this);
            if (resetDue_.exchange(false))
                resetLocked();
            pumpInput();
            cycles_ = cycleOffset_ + avr_->cycle;
        }
        // simavr runs faster than real time; hold it to the wall clock.
        const double simulatedS = cycles_.load() / kClockHz;
        const double wallS = std::chrono::duration<double>(Clock::now() - start).count();
        if (simulatedS > wallS + 0.0005) {
            std::this_thread::sleep_for(std::chrono::duration<double>(simulatedS - wallS));
        }
    }
}

std::uint16_t SimulatedUno::stackPointer() const {
    return static_cast<std::uint16_t>(avr_->data[R_SPL] | (avr_->data[R_SPH] << 8));
}

double SimulatedUno::timeS() const {
    return cycles_.load() / kClockHz;
}

void SimulatedUno::resetWhenOpened() {
    if (inotify_ >= 0)
        return;
    inotify_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (inotify_ < 0 || inotify_add_watch(inotify_, portPath_.c_str(), IN_OPEN) < 0)
        throw std::runtime_error("cannot watch " + portPath_ + " for opens");
    openWatch_ = std::thread([this] {
        alignas(inotify_event) char events[4096];
        while (!stop_) {
            pollfd fd{inotify_, POLLIN, 0};
            if (poll(&fd, 1, 5) <= 0)
                continue;
            const ssize_t n = read(inotify_, events, sizeof events);
            for (ssize_t at = 0; at < n;) {
                const auto* event = reinterpret_cast<const inotify_event*>(events + at);
                if (event->mask & IN_OPEN)
                    reset();
                at += static_cast<ssize_t>(sizeof(inotify_event) + event->len);
            }
        }
    });
}

void SimulatedUno::reset() {
    // Asked first, so the run loop applies it at its next instruction even if this thread
    // waits long for the MCU (a mutex is not fair to a thread that asks while another runs).
    resetDue_ = true;
    std::lock_guard<std::mutex> lock(avrMutex_);
    if (resetDue_.exchange(false))
        resetLocked();  // the run loop has stopped, or had not reached it yet
}

void SimulatedUno::resetLocked() {
    avr_reset(avr_);  // also clears simavr's cycle timers: start feeding the UART again
    constexpr std::uint16_t kMcusr = 0x54;
    constexpr std::uint8_t kExternalReset = 1 << 1;  // EXTRF
    avr_->data[kMcusr] |= kExternalReset;
    input_.clear();
    avr_cycle_timer_register(avr_, kCyclesPerByte, &SimulatedUno::feedByte, this);
}

std::vector<std::uint8_t> SimulatedUno::eeprom() {
    std::lock_guard<std::mutex> lock(avrMutex_);
    std::vector<std::uint8_t> bytes(kEepromSize);
    avr_eeprom_desc_t desc{nullptr, 0, kEepromSize};
    avr_ioctl(avr_, AVR_IOCTL_EEPROM_GET, &desc);
    if (desc.ee)
        std::memcpy(bytes.data(), desc.ee, kEepromSize);
    return bytes;
}

void SimulatedUno::writeEeprom(std::uint16_t offset, const std::vector<std::uint8_t>& bytes) {
    std::lock_guard<std::mutex> lock(avrMutex_);
    avr_eeprom_desc_t desc{const_cast<std::uint8_t*>(bytes.data()), offset,
                           static_cast<std::uint32_t>(bytes.size())};
    avr_ioctl(avr_, AVR_IOCTL_EEPROM_SET, &desc);
}

std::vector<std::uint8_t> SimulatedUno::flash(std::uint32_t from, std::uint32_t size) {
    std::lock_guard<std::mutex> lock(avrMutex_);
    if (from + size > avr_->flashend + 1u)
        throw std::out_of_range("beyond the simulated flash");
    return {avr_->flash + from, avr_->flash + from + size};
}

void SimulatedUno::powerCycle() {
    const std::vector<std::uint8_t> kept = eeprom();
    std::lock_guard<std::mutex> lock(avrMutex_);
    cycleOffset_ += avr_->cycle;
    terminate();
    input_.clear();
    boot(&kept);
}

}  // namespace ballplate::hil
