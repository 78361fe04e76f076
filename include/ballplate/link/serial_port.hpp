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

/// Thrown for a port that another program (or this one's loop) holds.
class PortInUseError : public LinkError {
  public:
    using LinkError::LinkError;
};

/// Takes the advisory lock (flock) on an open port's descriptor that every exclusive user of a
/// port takes; throws PortInUseError if another holds it.
void lockExclusively(int fd, const std::string& path);

/// The serial devices present that could be a rig (/dev/ttyACM*, /dev/ttyUSB*).
std::vector<std::string> listSerialPorts();

/// Whether a port is held against other programs while open.
enum class PortAccess {
    Exclusive,  ///< an advisory lock (flock) that other ballplate processes and the flasher see
    Shared,     ///< no lock: the stop byte must get through whoever holds the port
};

/// A raw 8N1 serial port (a device, a pty, or COMn) with line reads that never wait unbounded.
class SerialPort {
  public:
    /// Opens `path` at `baud`; throws LinkError naming the port and the reason (among them a
    /// port another program holds, for PortAccess::Exclusive).
    SerialPort(const std::string& path, unsigned baud, PortAccess access = PortAccess::Exclusive);

    /// Writes all of `bytes`; throws LinkError if the port failed.
    void write(const std::string& bytes);
    /// The next line (without '\n'), or nothing if none arrives within `timeout`; an empty
    /// line stands for kMaxPendingBytes of input dropped for want of a newline.
    /// Throws LinkError if the port failed.
    std::optional<std::string> readLine(std::chrono::milliseconds timeout);
    /// Writes one byte at once from any thread, ahead of nothing (the realtime stop byte);
    /// throws LinkError if the port failed.
    void writeUrgentByte(char byte);
    /// Bytes kept while waiting for a newline; more than this without one is dropped.
    static constexpr std::size_t kMaxPendingBytes = 1024;
    const std::string& path() const { return path_; }

  private:
    std::string path_;
    boost::asio::io_context io_;
    boost::asio::serial_port port_;
    std::string pending_;
};

}  // namespace ballplate::link
