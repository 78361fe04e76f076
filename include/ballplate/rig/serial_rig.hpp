#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "ballplate/rig/firmware_settings.hpp"
#include "ballplate/rig/rig.hpp"

namespace ballplate::link {
class FirmwareLink;
}

namespace ballplate::rig {

/// How the serial rig talks to the firmware.
struct SerialRigOptions {
    double rateHz = 100.0;  ///< setpoints per second (a fresh one is re-sent, feeding the watchdog)
    /// A setpoint older than this is no longer re-sent: a loop that stalls then lets the
    /// firmware's watchdog level the plate instead of holding it at its last tilt.
    std::chrono::milliseconds freshness{100};
    std::chrono::milliseconds replyTimeout{200};
    std::chrono::milliseconds firstBackoff{250};  ///< after a failure, wait this long …
    std::chrono::milliseconds maxBackoff{4000};   ///< … doubling up to this
    std::chrono::milliseconds bootWait{3000};     ///< for the banner after opening (Uno reset)
    /// The PCA9685 channels of servos 1..3 as calib/rig.json has them; if set, a firmware whose
    /// channel settings differ is refused (it would drive the wrong servos).
    std::optional<std::array<int, 3>> expectedChannels;
    /// The firmware settings the rig file implies (firmwareSettingsFor); if set, they are
    /// compared on every connection and the differences reported in health().
    std::optional<std::vector<FirmwareSetting>> expectedSettings;

    /// Each servo's pulse range (µs, servo 1 to 3): a pulse outside it, or not finite, is
    /// refused where it is written. The default is the protocol's 400–2600 µs.
    std::array<std::pair<double, double>, 3> pulseRangeUs{
        {{400.0, 2600.0}, {400.0, 2600.0}, {400.0, 2600.0}}};

    /// The defaults, expecting the firmware to have `rig`'s channels, settings and ranges.
    static SerialRigOptions forRig(const config::RigConfig& rig);
};

/// Why `pulsesUs` may not be sent (not finite, or outside `rangeUs`), empty if it may.
std::string pulseProblem(const std::array<double, 3>& pulsesUs,
                         const std::array<std::pair<double, double>, 3>& rangeUs);

/// The real plate through the firmware on a serial port. Its own thread owns the link: it
/// connects (and reconnects with back-off after an unplug), sends the latest setpoint at a
/// fixed rate while it is fresh, matches the replies, and records the link's health. write()
/// only swaps a mailbox, so the control loop never waits on the serial port.
class SerialRig : public Rig {
  public:
    SerialRig(std::string port, SerialRigOptions options = {});
    ~SerialRig() override;

    /// Starts the link thread and waits up to bootWait for a first connection; false (with the
    /// reason in health().lastError) if none, though the thread keeps trying.
    bool activate() override;
    /// Sends LEVEL, then stops the thread and closes the port.
    void deactivate() override;
    /// Takes the setpoint unless a pulse is not finite or outside its range (then counted in
    /// health().refusedByHost with the reason in lastError, and not sent).
    void write(const std::array<double, 3>& pulsesUs, double nowS) override;
    RigHealth health() const override;
    std::string name() const override { return port_; }
    RigKind kind() const override { return RigKind::Serial; }
    /// From any thread: the realtime stop byte goes on the wire now, ahead of any setpoint, and
    /// no setpoint is sent until clearAlarm(). False if no link is up to carry it.
    bool emergencyStop() override;
    /// Asks the link thread to send CLEAR (the operator acknowledged the alarm, a stop or a
    /// firmware restart, after which nothing is streamed until this call).
    void clearAlarm() override;
    /// Asks the link thread to write the expected settings to the firmware and store them
    /// (the operator agreed to make the firmware match the rig file).
    void writeExpectedSettings() { writeSettingsRequested_ = true; }

  private:
    void run();
    void connectAndServe();
    void fail(const std::string& why);
    void serve(link::FirmwareLink& firmware, const RigHealth& base);

    using Clock = std::chrono::steady_clock;
    std::string port_;
    SerialRigOptions options_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::optional<std::array<double, 3>> latest_;  // the mailbox
    Clock::time_point latestAt_{};
    RigHealth health_;
    bool connectedOnce_ = false;
    std::mutex liveMutex_;  // guards live_ between the link thread and emergencyStop()
    link::FirmwareLink* live_ = nullptr;
    std::atomic<bool> stop_{false};
    std::atomic<bool> levelOnStop_{false};
    std::atomic<bool> clearRequested_{false};
    std::atomic<bool> stopped_{false};  // the operator's stop: no setpoints until a clear
    std::atomic<bool> writeSettingsRequested_{false};
    std::thread thread_;
};

}  // namespace ballplate::rig
