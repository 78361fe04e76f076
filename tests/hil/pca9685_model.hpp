#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <vector>

struct avr_t;
struct avr_irq_t;

namespace ballplate::hil {

/// A PCA9685 on simavr's I²C bus. It decodes register writes (with auto-increment) into
/// per-channel pulse widths, applies channel changes at the STOP condition (OCH = 0, as the
/// firmware configures it), and logs every transaction that changed an output.
class Pca9685Model {
  public:
    /// One I²C transaction that changed outputs, at simulated `cycle`.
    struct Change {
        std::uint64_t cycle = 0;
        std::uint64_t startCycle = 0;  ///< the START that began it
        std::vector<int> channels;     ///< the channels this transaction changed
        std::array<int, 16> ticks{};   ///< every channel's on-time after it
    };

    explicit Pca9685Model(std::uint8_t address = 0x40, double oscillatorHz = 25e6);
    /// Connects to the AVR's TWI; call once per AVR instance.
    void attach(avr_t* avr);
    /// Takes the model off the bus and frees what attach() allocated (before the MCU goes).
    void detach();

    /// The pulse a channel outputs, in µs (0 when off or never set).
    double pulseUs(int channel) const;
    /// The on-time in ticks of a channel.
    int offTicks(int channel) const;
    int prescale() const;
    /// Every output-changing transaction so far.
    std::vector<Change> changes() const;
    /// Makes the chip stop acknowledging (an unplugged or dead board).
    void setResponding(bool responding);

  private:
    static void onTwi(avr_irq_t* irq, std::uint32_t value, void* self);
    void handle(std::uint32_t value);
    double tickUs() const;

    std::uint8_t address_;
    double oscillatorHz_;
    avr_t* avr_ = nullptr;
    avr_irq_t* irq_ = nullptr;
    mutable std::mutex mutex_;
    std::array<std::uint8_t, 256> registers_{};  // what the chip uses
    std::array<std::uint8_t, 256> pending_{};    // LED writes waiting for STOP
    std::uint16_t halted_ = 0;   // channels stopped by a sleep and not restarted since
    std::uint16_t touched_ = 0;  // channels whose registers this transaction wrote
    bool selected_ = false;
    std::uint64_t startCycle_ = 0;
    bool haveRegister_ = false;
    std::uint8_t pointer_ = 0;
    bool responding_ = true;
    std::vector<Change> changes_;
};

}  // namespace ballplate::hil
