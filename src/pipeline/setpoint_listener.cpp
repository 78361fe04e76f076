#include "ballplate/pipeline/setpoint_listener.hpp"

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::pipeline {
namespace {

// A setpoint is a few dozen bytes; anything longer than this is not one.
constexpr std::size_t kLongestDatagram = 1024;

}  // namespace

ListenAddress ListenAddress::parse(const std::string& text) {
    ListenAddress address;
    std::string port = text;
    if (const auto colon = text.rfind(':'); colon != std::string::npos) {
        if (colon == 0)
            throw config::ConfigError("setpoint address '" + text + "': expected [HOST:]PORT");
        address.host = text.substr(0, colon);
        port = text.substr(colon + 1);
    }
    if (port.empty() || port.size() > 5 ||
        port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
        throw config::ConfigError("setpoint address '" + text + "': the port must be 0–65535");
    address.port = static_cast<unsigned short>(std::stoi(port));
    return address;
}

SetpointDatagram parseSetpointDatagram(const std::string& text, double plateRadiusM) {
    const nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
    if (json.is_discarded() || !json.is_object())
        return {std::nullopt, "not a JSON object"};
    auto number = [&](const char* key) -> std::optional<double> {
        const auto it = json.find(key);
        if (it == json.end() || !it->is_number())
            return std::nullopt;
        return it->get<double>();
    };
    const auto x = number("x_m"), y = number("y_m");
    if (!x || !y)
        return {std::nullopt, "needs numbers \"x_m\" and \"y_m\""};
    if (!std::isfinite(*x) || !std::isfinite(*y))
        return {std::nullopt, "x_m and y_m must be finite"};
    if (std::hypot(*x, *y) > plateRadiusM) {
        char text[96];
        std::snprintf(text, sizeof text, "(%.3f, %.3f) m is off the plate (radius %.3f m)", *x, *y,
                      plateRadiusM);
        return {std::nullopt, text};
    }
    return {control::PathPoint{*x, *y}, {}};
}

struct SetpointListener::Socket {
    boost::asio::io_context io;
    boost::asio::ip::udp::socket socket{io};
};

SetpointListener::SetpointListener(const ListenAddress& address, double plateRadiusM)
    : address_(address), plateRadiusM_(plateRadiusM), socket_(std::make_unique<Socket>()) {
    boost::system::error_code error;
    const auto ip = boost::asio::ip::make_address(address.host, error);
    if (error)
        throw config::ConfigError("setpoint address '" + address.text() +
                                  "': the host must be an IP address (such as 127.0.0.1)");
    const boost::asio::ip::udp::endpoint endpoint{ip, address.port};
    socket_->socket.open(endpoint.protocol(), error);
    if (!error)
        socket_->socket.bind(endpoint, error);
    if (!error)
        socket_->socket.non_blocking(true, error);
    if (error)
        throw config::ConfigError("cannot listen for setpoints on " + address.text() + ": " +
                                  error.message());
    address_.port = socket_->socket.local_endpoint().port();
}

SetpointListener::~SetpointListener() = default;

void SetpointListener::poll(double nowS) {
    std::array<char, kLongestDatagram + 1> buffer;
    boost::asio::ip::udp::endpoint from;
    for (;;) {
        boost::system::error_code error;
        const std::size_t size =
            socket_->socket.receive_from(boost::asio::buffer(buffer), from, 0, error);
        if (error == boost::asio::error::would_block)
            return;
        if (error) {
            // A datagram too long for the buffer, or an error report: counted, then carry on.
            ++bad_;
            lastProblem_ = error.message();
            if (error == boost::asio::error::message_size)
                continue;
            return;
        }
        if (size > kLongestDatagram) {
            ++bad_;
            lastProblem_ = "longer than " + std::to_string(kLongestDatagram) + " bytes";
            continue;
        }
        const SetpointDatagram datagram =
            parseSetpointDatagram(std::string(buffer.data(), size), plateRadiusM_);
        if (!datagram.point) {
            ++bad_;
            lastProblem_ = datagram.problem;
            continue;
        }
        ++received_;
        latest_ = datagram.point;
        latestS_ = nowS;
    }
}

bool SetpointListener::stale(double nowS) const {
    return !latest_ || nowS - latestS_ > kStaleS;
}

std::string SetpointListener::describe(double nowS) const {
    std::string text = "UDP " + address_.text() + ": " + std::to_string(received_) + " points, " +
                       std::to_string(bad_) + " bad";
    if (!latest_)
        return text + " (none yet)";
    if (stale(nowS))
        return text + " (stale: holding the last)";
    return text;
}

}  // namespace ballplate::pipeline
