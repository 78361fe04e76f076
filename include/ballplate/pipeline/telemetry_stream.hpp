#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "ballplate/pipeline/loop_snapshot.hpp"

namespace ballplate::pipeline {

/// Where the stream goes: a UDP host and port (PlotJuggler's UDP server listens on 9870).
struct StreamTarget {
    std::string host = "127.0.0.1";
    unsigned short port = 9870;

    /// "host:port" → a target; throws config::ConfigError if it is not one.
    static StreamTarget parse(const std::string& text);
    std::string text() const { return host + ":" + std::to_string(port); }
};

/// One loop tick as a flat JSON object (PlotJuggler's JSON parser): "timestamp" in seconds,
/// then every value with its unit in its name.
std::string telemetryJson(const LoopSnapshot& snapshot);

/// Streams every tick as one JSON datagram over UDP. A send never waits: with nothing
/// listening the datagram is simply lost (and counted), so the loop is never slowed.
class TelemetryStream {
  public:
    /// Opens a UDP socket toward `target`; throws config::ConfigError if the host is not an
    /// address this machine can send to.
    explicit TelemetryStream(const StreamTarget& target);
    ~TelemetryStream();

    /// Sends one tick (on the loop's thread).
    void send(const LoopSnapshot& snapshot);
    /// Datagrams handed to the network, and those refused (nothing listening, buffer full).
    unsigned long long sent() const { return sent_; }
    unsigned long long failed() const { return failed_; }
    const StreamTarget& target() const { return target_; }

  private:
    struct Socket;
    StreamTarget target_;
    std::unique_ptr<Socket> socket_;
    std::atomic<unsigned long long> sent_{0};
    std::atomic<unsigned long long> failed_{0};
};

}  // namespace ballplate::pipeline
