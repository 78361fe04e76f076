#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "ballplate/rig/rig.hpp"

namespace ballplate::rig {

/// How the serial rig talks to the firmware.
struct SerialRigOptions {
    double rateHz = 100.0;  ///< setpoints per second (the latest is re-sent, feeding the watchdog)
    std::chrono::milliseconds replyTimeout{200};
    std::chrono::milliseconds firstBackoff{250};  ///< after a failure, wait this long …
    std::chrono::milliseconds maxBackoff{4000};   ///< … doubling up to this
    std::chrono::milliseconds bootWait{3000};     ///< for the banner after opening (Uno reset)
    /// The PCA9685 channels of servos 1..3 as calib/rig.json has them; if set, a firmware whose
    /// channel settings differ is refused (it would drive the wrong servos).
    std::optional<std::array<int, 3>> expectedChannels;
};

/// The real plate through the firmware on a serial port. Its own thread owns the link: it
/// connects (and reconnects with back-off after an unplug), sends the latest setpoint at a
/// fixed rate, matches the replies, and records the link's health. write() only swaps a
/// mailbox, so the control loop never waits on the serial port.
class SerialRig : public Rig {
  public:
    SerialRig(std::string port, SerialRigOptions options = {});
    ~SerialRig() override;

    /// Starts the link thread and waits up to bootWait for a first connection; false (with the
    /// reason in health().lastError) if none, though the thread keeps trying.
    bool activate() override;
    /// Sends LEVEL, then stops the thread and closes the port.
    void deactivate() override;
    void write(const std::array<double, 3>& pulsesUs, double nowS) override;
    RigHealth health() const override;
    std::string name() const override { return port_; }
    /// Asks the link thread to send CLEAR (the operator acknowledged the alarm).
    void clearAlarm() { clearRequested_ = true; }

  private:
    void run();

    std::string port_;
    SerialRigOptions options_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::optional<std::array<double, 3>> latest_;  // the mailbox
    RigHealth health_;
    bool connectedOnce_ = false;
    std::atomic<bool> stop_{false};
    std::atomic<bool> levelOnStop_{false};
    std::atomic<bool> clearRequested_{false};
    std::thread thread_;
};

}  // namespace ballplate::rig
