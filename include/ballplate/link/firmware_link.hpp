#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "ballplate/link/serial_port.hpp"

namespace ballplate::link {

/// What the firmware says when it (re)starts.
struct Banner {
    std::string firmwareVersion;
    int protocolVersion = 0;
    std::string resetCause;  ///< MCUSR as two hex digits
};

/// The answer to one command.
struct Reply {
    bool answered = false;  ///< false: no matching reply within the timeout
    bool ok = false;        ///< "ok"; otherwise `errorCode` says why
    int errorCode = 0;
    std::string payload;  ///< the text after "ok <seq> "
    double roundTripS = 0.0;
};

/// Counters of the link's health.
struct LinkHealth {
    std::uint64_t commands = 0;
    std::uint64_t timeouts = 0;  ///< commands with no reply in time
    std::uint64_t errors = 0;    ///< "error:N" replies
    std::uint64_t badLines = 0;  ///< received lines that failed their CRC or grammar
    std::uint64_t resets = 0;    ///< boot banners seen after the first
    std::uint64_t alarms = 0;
    std::uint64_t streamed = 0;        ///< SETs sent by sendSetpoint
    std::uint64_t streamedOk = 0;      ///< of those, answered "ok"
    std::uint64_t misses = 0;          ///< of those, not answered within the timeout
    std::uint64_t refusedInAlarm = 0;  ///< of those, refused with error:8 (alarm)
    double lastRoundTripS = 0.0;
};

/// The host side of firmware/PROTOCOL.md over one serial port: waits for the boot banner,
/// checks the protocol version, numbers every command, matches each reply by its sequence
/// number within a timeout, and notes pushes (alarms, resets). One thread at a time.
class FirmwareLink {
  public:
    /// Opens `port` and waits up to `bootWait` for the banner (opening resets an Uno).
    /// Throws LinkError if the port fails, no banner comes, or the protocol differs.
    explicit FirmwareLink(const std::string& port,
                          std::chrono::milliseconds bootWait = std::chrono::milliseconds(3000));

    /// Sends "VERB args" and waits up to `timeout` for its reply.
    Reply request(const std::string& verbAndArguments,
                  std::chrono::milliseconds timeout = std::chrono::milliseconds(200));
    /// SET with three pulses in µs (two decimals on the wire).
    Reply setPulses(const std::array<double, 3>& pulsesUs,
                    std::chrono::milliseconds timeout = std::chrono::milliseconds(200));
    /// Streams a SET without waiting: its reply is matched later by collectReplies(), so a
    /// fixed-rate sender never blocks on the link and never builds a queue.
    void sendSetpoint(const std::array<double, 3>& pulsesUs);
    /// Reads for up to `wait`, matching replies to streamed SETs by sequence number. A SET not
    /// answered within `timeout` of sending counts as a miss.
    void collectReplies(std::chrono::milliseconds wait,
                        std::chrono::milliseconds timeout = std::chrono::milliseconds(200));
    /// Streamed SETs still waiting for their reply.
    std::size_t outstanding() const { return outstanding_.size(); }
    /// Sends the realtime stop byte: the firmware alarms and eases to neutral at once. Unlike
    /// everything else here it may be called from another thread, while the link lives.
    void sendStop();
    /// Reads pushes for up to `wait` (e.g. to see an alarm while idle).
    void pollPushes(std::chrono::milliseconds wait);

    const Banner& banner() const { return banner_; }
    const LinkHealth& health() const { return health_; }
    /// The last alarm code pushed (0 if none since the last CLEAR through this link).
    int lastAlarm() const { return lastAlarm_; }
    /// True if the firmware said it restored default settings (bad or old EEPROM block).
    bool settingsWereRestored() const { return !settingsRestoredReason_.empty(); }
    /// Why: "crc" or "version" (empty if the settings were not restored).
    const std::string& settingsRestoredReason() const { return settingsRestoredReason_; }
    const std::string& port() const { return port_->path(); }

  private:
    bool handleLine(const std::string& line, std::optional<std::uint16_t> awaited, Reply* reply);
    void handlePush(const std::string& text);

    std::unique_ptr<SerialPort> port_;
    Banner banner_;
    LinkHealth health_;
    std::uint16_t nextSeq_ = 1;
    int lastAlarm_ = 0;
    std::string settingsRestoredReason_;
    struct InFlight {
        std::uint16_t seq;
        std::chrono::steady_clock::time_point sent;
    };
    std::deque<InFlight> outstanding_;  // streamed SETs, oldest first
};

}  // namespace ballplate::link
