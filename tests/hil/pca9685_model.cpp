#include "pca9685_model.hpp"

#include <simavr/avr_twi.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>

namespace ballplate::hil {
namespace {

constexpr int kMode1 = 0x00;
constexpr int kLed0 = 0x06;
constexpr int kAllLed = 0xFA;
constexpr int kPreScale = 0xFE;
constexpr std::uint8_t kSleep = 0x10;
constexpr std::uint8_t kAutoIncrement = 0x20;
constexpr std::uint8_t kRestart = 0x80;

const char* kIrqNames[2] = {"8>pca9685.in", "32<pca9685.out"};

bool isLedRegister(int reg) {
    return (reg >= kLed0 && reg < kLed0 + 64) || (reg >= kAllLed && reg < kAllLed + 4);
}

}  // namespace

Pca9685Model::Pca9685Model(std::uint8_t address, double oscillatorHz)
    : address_(address), oscillatorHz_(oscillatorHz) {
    registers_[kMode1] = kSleep;  // power-on state
    registers_[kPreScale] = 0x1E;
    pending_ = registers_;
}

void Pca9685Model::attach(avr_t* avr) {
    avr_ = avr;
    irq_ = avr_alloc_irq(&avr->irq_pool, 0, 2, kIrqNames);
    avr_irq_register_notify(irq_ + TWI_IRQ_OUTPUT, &Pca9685Model::onTwi, this);
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT),
                    irq_ + TWI_IRQ_OUTPUT);
    avr_connect_irq(irq_ + TWI_IRQ_INPUT,
                    avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT));
}

void Pca9685Model::detach() {
    if (!avr_ || !irq_)
        return;
    avr_irq_unregister_notify(irq_ + TWI_IRQ_OUTPUT, &Pca9685Model::onTwi, this);
    avr_unconnect_irq(avr_io_getirq(avr_, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT),
                      irq_ + TWI_IRQ_OUTPUT);
    avr_unconnect_irq(irq_ + TWI_IRQ_INPUT,
                      avr_io_getirq(avr_, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT));
    avr_free_irq(irq_, 2);
    irq_ = nullptr;
    avr_ = nullptr;
}

void Pca9685Model::onTwi(avr_irq_t*, std::uint32_t value, void* self) {
    static_cast<Pca9685Model*>(self)->handle(value);
}

void Pca9685Model::handle(std::uint32_t value) {
    avr_twi_msg_irq_t message;
    message.u.v = value;
    const std::uint8_t condition = message.u.twi.msg;
    std::lock_guard<std::mutex> lock(mutex_);
    if (condition & TWI_COND_STOP) {
        if (selected_) {
            Change change;
            change.cycle = avr_->cycle;
            change.startCycle = startCycle_;
            for (int ch = 0; ch < 16; ++ch) {
                bool changed = false;
                for (int k = 0; k < 4; ++k) {
                    const int reg = kLed0 + 4 * ch + k;
                    changed = changed || registers_[reg] != pending_[reg];
                    registers_[reg] = pending_[reg];
                }
                if (changed)
                    change.channels.push_back(ch);
            }
            for (int reg = kAllLed; reg < kAllLed + 4; ++reg) {
                if (registers_[reg] != pending_[reg]) {
                    registers_[reg] = pending_[reg];
                    // ALL_LED registers write every channel at once.
                    for (int ch = 0; ch < 16; ++ch)
                        registers_[kLed0 + 4 * ch + (reg - kAllLed)] = pending_[reg];
                    change.channels.assign({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
                }
            }
            pending_ = registers_;
            halted_ &= static_cast<std::uint16_t>(~touched_);
            touched_ = 0;
            for (int ch = 0; ch < 16; ++ch) {
                const int base = kLed0 + 4 * ch;
                change.ticks[ch] =
                    (registers_[base + 3] & 0x10)
                        ? 0
                        : ((registers_[base + 3] & 0x0F) << 8) | registers_[base + 2];
            }
            if (!change.channels.empty())
                changes_.push_back(change);
        }
        selected_ = false;
    }
    if (condition & TWI_COND_START) {
        selected_ = false;
        haveRegister_ = false;
        if (responding_ && (message.u.twi.addr >> 1) == address_) {
            selected_ = true;
            startCycle_ = avr_->cycle;
            avr_raise_irq(irq_ + TWI_IRQ_INPUT,
                          avr_twi_irq_msg(TWI_COND_ACK, message.u.twi.addr, 1));
        }
    }
    if (!selected_)
        return;
    if (condition & TWI_COND_WRITE) {
        avr_raise_irq(irq_ + TWI_IRQ_INPUT, avr_twi_irq_msg(TWI_COND_ACK, message.u.twi.addr, 1));
        const std::uint8_t data = message.u.twi.data;
        if (!haveRegister_) {
            pointer_ = data;
            haveRegister_ = true;
            return;
        }
        if (isLedRegister(pointer_)) {
            pending_[pointer_] = data;
            if (pointer_ >= kAllLed)
                touched_ = 0xFFFF;
            else
                touched_ |= static_cast<std::uint16_t>(1u << ((pointer_ - kLed0) / 4));
        } else if (pointer_ == kMode1) {
            // Datasheet 7.3.1.1: sleep stops every output; waking does not restart them. Only
            // RESTART (bit 7, once awake) or a fresh write of a channel's registers does.
            registers_[kMode1] = pending_[kMode1] = data;
            if (data & kSleep)
                halted_ = 0xFFFF;
            else if (data & kRestart)
                halted_ = 0;
        } else if (pointer_ == kPreScale) {
            // Datasheet: PRE_SCALE can only be set while the chip sleeps.
            if (registers_[kMode1] & kSleep)
                registers_[kPreScale] = pending_[kPreScale] = data;
        } else {
            registers_[pointer_] = pending_[pointer_] = data;
        }
        if (registers_[kMode1] & kAutoIncrement)
            ++pointer_;
    }
    if (condition & TWI_COND_READ) {
        avr_raise_irq(irq_ + TWI_IRQ_INPUT,
                      avr_twi_irq_msg(TWI_COND_READ, message.u.twi.addr, registers_[pointer_]));
        if (registers_[kMode1] & kAutoIncrement)
            ++pointer_;
    }
}

double Pca9685Model::tickUs() const {
    return 1e6 * (registers_[kPreScale] + 1) / oscillatorHz_;
}

int Pca9685Model::offTicks(int channel) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const int base = kLed0 + 4 * channel;
    if (registers_[base + 3] & 0x10)
        return 0;  // full off
    return ((registers_[base + 3] & 0x0F) << 8) | registers_[base + 2];
}

double Pca9685Model::pulseUs(int channel) const {
    const int ticks = offTicks(channel);
    std::lock_guard<std::mutex> lock(mutex_);
    const int base = kLed0 + 4 * channel;
    const int on = ((registers_[base + 1] & 0x0F) << 8) | registers_[base];
    if ((registers_[kMode1] & kSleep) || (halted_ & (1u << channel)) || ticks == 0)
        return 0.0;
    return (ticks - on) * tickUs();
}

int Pca9685Model::prescale() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return registers_[kPreScale];
}

std::vector<Pca9685Model::Change> Pca9685Model::changes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return changes_;
}

void Pca9685Model::setResponding(bool responding) {
    std::lock_guard<std::mutex> lock(mutex_);
    responding_ = responding;
}

}  // namespace ballplate::hil
