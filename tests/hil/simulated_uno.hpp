#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pca9685_model.hpp"

struct avr_t;

namespace ballplate::hil {

/// The real firmware ELF on a simulated ATmega328P at 16 MHz (simavr), run in real time on its
/// own thread, its UART bridged to a pseudo-terminal and a PCA9685 model on its I²C bus.
class SimulatedUno {
  public:
    /// Loads `elfPath` (empty: an erased application section) and, if `bootloaderHex` is given,
    /// that bootloader (Intel HEX) at its own addresses as the reset vector, as the BOOTRST fuse
    /// of a real Uno does; then starts running. Throws std::runtime_error if it cannot.
    explicit SimulatedUno(const std::string& elfPath, const std::string& bootloaderHex = {});
    ~SimulatedUno();
    SimulatedUno(const SimulatedUno&) = delete;
    SimulatedUno& operator=(const SimulatedUno&) = delete;

    /// The device a host opens, like /dev/ttyACM0.
    const std::string& portPath() const { return portPath_; }
    /// The PCA9685 the firmware drives.
    Pca9685Model& pca() { return *pca_; }
    /// Simulated time since power-up, in seconds.
    double timeS() const;
    /// True if the firmware crashed (the simulation then stops).
    bool crashed() const { return crashed_.load(); }
    /// Simulated cycles since power-up (16 per µs).
    std::uint64_t cycles() const { return cycles_.load(); }
    /// Cycles at which the last byte from the host entered the UART.
    std::uint64_t lastRxCycle() const { return lastRxCycle_.load(); }
    /// Cycles at which the last stop byte (0x18) entered the UART; 0 if none yet.
    std::uint64_t stopByteCycle() const { return stopByteCycle_.load(); }
    /// Cuts (false) or restores the wire from the host to the Uno; bytes sent meanwhile are lost.
    void setHostToUnoConnected(bool connected) { rxConnected_ = connected; }
    /// Presses reset: the MCU restarts (MCUSR says external reset, which is what makes a
    /// bootloader wait for an upload), EEPROM and the PCA9685 keep their contents.
    void reset();
    /// From now on, every open of the port resets the MCU, as a real Uno's DTR line does when a
    /// host opens it (avrdude, the flasher, a link): the bootloader then listens from the open
    /// on, however long the host took to start.
    void resetWhenOpened();
    /// Presses reset while the firmware is in the middle of sending a line (within two bytes of
    /// the next one it sends), so the host holds part of a reply when the boot banner comes.
    void resetMidLine() { resetOnOutput_ = true; }
    /// `size` bytes of program flash from byte address `from`.
    std::vector<std::uint8_t> flash(std::uint32_t from, std::uint32_t size);
    /// Cuts power and restores it: a new MCU and PCA9685, the EEPROM kept.
    void powerCycle();
    /// The EEPROM contents (1 KiB).
    std::vector<std::uint8_t> eeprom();
    /// Overwrites EEPROM bytes at `offset` (takes effect for the firmware's next read).
    void writeEeprom(std::uint16_t offset, const std::vector<std::uint8_t>& bytes);

  private:
    // The MCU's stack pointer now (with the MCU held, or from its own thread).
    std::uint16_t stackPointer() const;
    void boot(const std::vector<std::uint8_t>* eeprom);
    void terminate();
    void run();
    void pumpInput();
    static std::uint64_t feedByte(avr_t* avr, std::uint64_t when, void* self);
    static void onUartOutput(struct avr_irq_t*, std::uint32_t value, void* self);
    static void onXon(struct avr_irq_t*, std::uint32_t value, void* self);
    static void onXoff(struct avr_irq_t*, std::uint32_t value, void* self);
    struct UartHook {
        int irq;
        void (*notify)(struct avr_irq_t*, std::uint32_t, void*);
    };
    static const UartHook kUartHooks[3];

    void loadBootloader();
    void resetLocked();  // with avrMutex_ held

    std::string elfPath_;
    std::string bootloaderHex_;
    std::string portPath_;
    int master_ = -1;
    int slave_ = -1;
    avr_t* avr_ = nullptr;
    std::unique_ptr<Pca9685Model> pca_;
    std::mutex avrMutex_;  // guards avr_ between the run thread and requests
    std::thread thread_;
    std::thread openWatch_;  // resetWhenOpened's inotify reader
    int inotify_ = -1;
    std::atomic<bool> stop_{false};
    std::atomic<bool> xon_{false};
    std::atomic<bool> crashed_{false};
    std::atomic<bool> rxConnected_{true};
    std::atomic<bool> resetOnOutput_{false};
    // A reset asked for (by the UART hook inside avr_run, or by reset() from another thread),
    // applied by whoever holds the MCU next: the run loop ends its batch on it.
    std::atomic<bool> resetDue_{false};
    std::atomic<std::uint64_t> cycles_{0};
    std::atomic<std::uint64_t> lastRxCycle_{0};
    std::atomic<std::uint64_t> stopByteCycle_{0};
    static constexpr std::uint8_t kStopByte = 0x18;
    std::uint64_t cycleOffset_ = 0;  // cycles of earlier MCU instances (power cycles)
    std::deque<std::uint8_t> input_;
};

/// Polls every 5 ms until `done()`, for at most `limitS` of `uno`'s own simulated time (which
/// slows down with the machine, so a loaded machine does not fail the wait); returns `done()`.
template <typename Done>
bool waitOnUno(SimulatedUno& uno, double limitS, Done done) {
    const double until = uno.timeS() + limitS;
    while (!done() && uno.timeS() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return done();
}

}  // namespace ballplate::hil
