#include "ballplate/pipeline/telemetry_stream.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <cstdio>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::pipeline {

StreamTarget StreamTarget::parse(const std::string& text) {
    const auto colon = text.rfind(':');
    StreamTarget target;
    if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size())
        throw config::ConfigError("telemetry target '" + text + "': expected HOST:PORT");
    target.host = text.substr(0, colon);
    const std::string port = text.substr(colon + 1);
    if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 ||
        std::stoi(port) < 1 || std::stoi(port) > 65535)
        throw config::ConfigError("telemetry target '" + text + "': the port must be 1–65535");
    target.port = static_cast<unsigned short>(std::stoi(port));
    return target;
}

std::string telemetryJson(const LoopSnapshot& s) {
    const char* mode = s.stopped                     ? "stopped"
                       : s.mode == LoopMode::Balance ? "balance"
                       : s.mode == LoopMode::Manual  ? "manual"
                                                     : "level";
    char text[1024];
    const auto& t = s.timings;
    std::snprintf(
        text, sizeof text,
        "{\"timestamp\":%.6f,\"mode\":\"%s\",\"ball_found\":%d,\"ball_x_m\":%.6f,"
        "\"ball_y_m\":%.6f,\"setpoint_x_m\":%.6f,\"setpoint_y_m\":%.6f,\"tilt_alpha_rad\":%.6f,"
        "\"tilt_beta_rad\":%.6f,\"measured_alpha_rad\":%.6f,\"measured_beta_rad\":%.6f,"
        "\"pulse1_us\":%.2f,\"pulse2_us\":%.2f,\"pulse3_us\":%.2f,\"capture_s\":%.6f,"
        "\"plate_s\":%.6f,\"ball_s\":%.6f,\"control_s\":%.6f,\"send_s\":%.6f,\"total_s\":%.6f,"
        "\"end_to_end_s\":%.6f,\"fps_hz\":%.2f,\"stopped\":%d}",
        s.timeS, mode, s.ballFound ? 1 : 0, s.ballXM, s.ballYM, s.setpoint.xM, s.setpoint.yM,
        s.commandTilt.alphaRad, s.commandTilt.betaRad,
        s.measuredTiltValid ? s.measuredTilt.alphaRad : 0.0,
        s.measuredTiltValid ? s.measuredTilt.betaRad : 0.0, s.pulsesUs[0], s.pulsesUs[1],
        s.pulsesUs[2], t.captureS, t.plateS, t.ballS, t.controlS, t.sendS, t.totalS, t.endToEndS,
        s.fps, s.stopped ? 1 : 0);
    return text;
}

struct TelemetryStream::Socket {
    boost::asio::io_context io;
    boost::asio::ip::udp::socket socket{io};
    boost::asio::ip::udp::endpoint to;
};

TelemetryStream::TelemetryStream(const StreamTarget& target)
    : target_(target), socket_(std::make_unique<Socket>()) {
    boost::system::error_code error;
    const auto address = boost::asio::ip::make_address(target.host, error);
    if (error)
        throw config::ConfigError("telemetry target '" + target.text() +
                                  "': the host must be an IP address (such as 127.0.0.1)");
    socket_->to = {address, target.port};
    socket_->socket.open(socket_->to.protocol(), error);
    if (!error)
        socket_->socket.non_blocking(true, error);
    if (error)
        throw config::ConfigError("telemetry: cannot open a UDP socket: " + error.message());
}

TelemetryStream::~TelemetryStream() = default;

void TelemetryStream::send(const LoopSnapshot& snapshot) {
    const std::string datagram = telemetryJson(snapshot);
    boost::system::error_code error;
    socket_->socket.send_to(boost::asio::buffer(datagram), socket_->to, 0, error);
    if (error)
        ++failed_;  // nobody listening, or the buffer is full: the tick is simply not streamed
    else
        ++sent_;
}

}  // namespace ballplate::pipeline
