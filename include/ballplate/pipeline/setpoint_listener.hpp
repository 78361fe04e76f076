#pragma once

#include <memory>
#include <optional>
#include <string>

#include "ballplate/control/trajectory.hpp"
#include "ballplate/pipeline/telemetry_stream.hpp"

namespace ballplate::pipeline {

/// Where setpoints are listened for: 127.0.0.1 unless an address is given.
struct ListenAddress {
    std::string host = "127.0.0.1";
    unsigned short port = 9871;

    /// "PORT" or "HOST:PORT" → an address; throws config::ConfigError if it is not one.
    static ListenAddress parse(const std::string& text);
    std::string text() const { return host + ":" + std::to_string(port); }
};

/// One setpoint datagram: a JSON object with "x_m" and "y_m" (plate metres, finite, on the
/// plate). Returns the point, or the reason it is not one.
struct SetpointDatagram {
    std::optional<control::PathPoint> point;
    std::string problem;
};
SetpointDatagram parseSetpointDatagram(const std::string& text, double plateRadiusM);

/// Setpoints from outside (a program, a joystick bridge) as UDP datagrams of JSON, one point
/// each, read without waiting on the loop's thread. Bad datagrams are counted and ignored; a
/// stream that has gone quiet for kStaleS holds its last point.
class SetpointListener {
  public:
    /// No datagram for this long and the stream counts as stale.
    static constexpr double kStaleS = 0.5;

    /// Binds a UDP socket to `address` (port 0: any free one); throws config::ConfigError if
    /// the address is not this machine's or the port is taken. Points further than
    /// `plateRadiusM` from the centre are refused.
    SetpointListener(const ListenAddress& address, double plateRadiusM);
    ~SetpointListener();

    /// Reads every datagram waiting, stamping them with the loop's time `nowS`.
    void poll(double nowS);
    /// The latest good point, if any came.
    const std::optional<control::PathPoint>& latest() const { return latest_; }
    /// Whether no good point came for kStaleS before `nowS` (or none ever).
    bool stale(double nowS) const;
    unsigned long long received() const { return received_; }
    unsigned long long bad() const { return bad_; }
    /// Why the last bad datagram was refused.
    const std::string& lastProblem() const { return lastProblem_; }
    /// The address bound (with the port the system chose for port 0).
    const ListenAddress& address() const { return address_; }
    /// For people: "UDP 127.0.0.1:9871: 120 points, 2 bad (stale: holding the last)".
    std::string describe(double nowS) const;

  private:
    struct Socket;
    ListenAddress address_;
    double plateRadiusM_;
    std::unique_ptr<Socket> socket_;
    std::optional<control::PathPoint> latest_;
    double latestS_ = 0.0;
    unsigned long long received_ = 0;
    unsigned long long bad_ = 0;
    std::string lastProblem_;
};

}  // namespace ballplate::pipeline
