#pragma once

#include <array>
#include <string>
#include <vector>

namespace ballplate::rig {

/// How a rig is doing, for the status bar and logs.
struct RigHealth {
    bool connected = false;
    std::string firmwareVersion;
    std::string lastError;    ///< empty when all is well
    int alarm = 0;            ///< the firmware's alarm code, 0 when none
    double roundTripS = 0.0;  ///< last command's round trip
    unsigned long long setpointsSent = 0;
    unsigned long long misses = 0;  ///< setpoints with no reply in time
    unsigned long long resets = 0;  ///< firmware restarts seen
    unsigned long long reconnects = 0;
    unsigned long long refused = 0;  ///< setpoints the firmware refused for its alarm (error:8)
    unsigned long long refusedByHost = 0;  ///< setpoints refused before the wire (out of range)
    bool streaming = false;  ///< a fresh setpoint is being re-sent (false: stale or none)
    /// Where the firmware's settings differ from the rig file, one line each (empty: agree).
    std::vector<std::string> settingsMismatch;
};

/// What stands behind a Rig.
enum class RigKind {
    Twin,    ///< the digital twin: nothing real moves
    Serial,  ///< the firmware on a serial port: a real plate
};

/// The seam between the controller and a plate: the digital twin or the real rig through the
/// firmware. The controller runs the same code on both.
class Rig {
  public:
    virtual ~Rig() = default;

    /// Starts the rig (opens the link, or starts the twin). False with `health().lastError`
    /// set if it cannot; a rig that reconnects by itself may still succeed later.
    virtual bool activate() = 0;
    /// Levels the plate and stops.
    virtual void deactivate() = 0;
    /// Hands over the latest servo pulses (µs, servo 1 to 3); never blocks, never queues:
    /// a newer call replaces an older one not yet sent.
    virtual void write(const std::array<double, 3>& pulsesUs, double nowS) = 0;
    /// A snapshot of the rig's health.
    virtual RigHealth health() const = 0;
    /// The emergency stop, callable from any thread: stops the plate at once by the fastest
    /// means the rig has. False if it has none (the twin: the loop levels it).
    virtual bool emergencyStop() { return false; }
    /// The operator acknowledged an alarm: the rig may move again when told to.
    virtual void clearAlarm() {}
    /// What this rig is, for people ("digital twin", "/dev/ttyACM0").
    virtual std::string name() const = 0;
    /// What this rig is, for code.
    virtual RigKind kind() const = 0;
};

}  // namespace ballplate::rig
