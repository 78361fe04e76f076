#include "ballplate/link/serial_port.hpp"

#include <sys/file.h>
#include <termios.h>
#include <unistd.h>
#include <boost/asio/buffer.hpp>
#include <boost/asio/write.hpp>
#include <boost/system/error_code.hpp>

#include <algorithm>
#include <filesystem>

namespace ballplate::link {

std::vector<std::string> listSerialPorts() {
    std::vector<std::string> ports;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator("/dev", error)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("ttyACM", 0) == 0 || name.rfind("ttyUSB", 0) == 0) {
            ports.push_back(entry.path().string());
        }
    }
    std::sort(ports.begin(), ports.end());
    return ports;
}

void lockExclusively(int fd, const std::string& path) {
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        throw PortInUseError(path +
                             ": in use by another connection (the window's loop, a "
                             "`ballplate link` or the flasher): disconnect it first");
    }
}

SerialPort::SerialPort(const std::string& path, unsigned baud, PortAccess access)
    : path_(path), port_(io_) {
    boost::system::error_code error;
    port_.open(path, error);
    if (error)
        throw LinkError(path + ": cannot open: " + error.message());
    if (access == PortAccess::Exclusive)
        lockExclusively(port_.native_handle(), path);
    using boost::asio::serial_port_base;
    port_.set_option(serial_port_base::baud_rate(baud), error);
    if (!error)
        port_.set_option(serial_port_base::character_size(8), error);
    if (!error)
        port_.set_option(serial_port_base::parity(serial_port_base::parity::none), error);
    if (!error)
        port_.set_option(serial_port_base::stop_bits(serial_port_base::stop_bits::one), error);
    if (!error) {
        port_.set_option(serial_port_base::flow_control(serial_port_base::flow_control::none),
                         error);
    }
    if (error)
        throw LinkError(path + ": cannot configure: " + error.message());
}

void SerialPort::write(const std::string& bytes) {
    boost::system::error_code error;
    boost::asio::write(port_, boost::asio::buffer(bytes), error);
    if (error)
        throw LinkError(path_ + ": write failed: " + error.message());
}

std::optional<std::string> SerialPort::readLine(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
        const auto newline = pending_.find('\n');
        if (newline != std::string::npos) {
            std::string line = pending_.substr(0, newline);
            pending_.erase(0, newline + 1);
            return line;
        }
        const auto now = std::chrono::steady_clock::now();
        if (now >= deadline)
            return std::nullopt;
        char buffer[256];
        boost::system::error_code error;
        std::size_t received = 0;
        bool done = false;
        port_.async_read_some(boost::asio::buffer(buffer),
                              [&](const boost::system::error_code& e, std::size_t n) {
                                  error = e;
                                  received = n;
                                  done = true;
                              });
        io_.restart();
        io_.run_for(deadline - now);
        if (!done) {
            port_.cancel();  // the wait is bounded: give up on this read
            io_.restart();
            io_.run();
            return std::nullopt;
        }
        if (error)
            throw LinkError(path_ + ": read failed: " + error.message());
        pending_.append(buffer, received);
        // A flood without newlines is noise, not a line: drop it, and say so with an empty line
        // (which no parser accepts), rather than let the buffer grow without end.
        if (pending_.size() > kMaxPendingBytes && pending_.find('\n') == std::string::npos) {
            pending_.clear();
            return std::string();
        }
    }
}

void SerialPort::writeUrgentByte(char byte) {
    // write(2) on the descriptor is safe beside the owner's own reads and writes; a tty takes
    // one byte whole, so it lands between the bytes of any line being written.
    if (::write(port_.native_handle(), &byte, 1) != 1)
        throw LinkError(path_ + ": write failed");
}

}  // namespace ballplate::link
