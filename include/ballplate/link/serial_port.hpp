#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballplate::link {

/// A serial port that cannot be opened or has failed (unplugged, permissions, …).
class LinkError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// The serial devices present that could be a rig (/dev/ttyACM*, /dev/ttyUSB*).
std::vector<std::string> listSerialPorts();

/// A raw 8N1 serial port (a device, a pty, or COMn) with line reads that never wait unbounded.
class SerialPort {
  public:
    /// Opens `path` at `baud`; throws LinkError naming the port and the reason.
    SerialPort(const std::string& path, unsigned baud);

    /// Writes all of `bytes`; throws LinkError if the port failed.
    void write(const std::string& bytes);
    /// The next line (without '\n'), or nothing if none arrives within `timeout`.
    /// Throws LinkError if the port failed.
    std::optional<std::string> readLine(std::chrono::milliseconds timeout);
    /// Drops anything received but not read yet.
    void discardInput();
    const std::string& path() const { return path_; }

  private:
    std::string path_;
    boost::asio::io_context io_;
    boost::asio::serial_port port_;
    std::string pending_;
};

}  // namespace ballplate::link
