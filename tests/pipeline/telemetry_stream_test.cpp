// Each loop tick as a JSON datagram over UDP (PlotJuggler's UDP server and JSON parser), read
// back here through a real socket on the loopback.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "../test_time.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/loop_service.hpp"
#include "loop_fixture.hpp"

namespace ballplate::pipeline {
namespace {

using namespace testing_support;
namespace asio = boost::asio;

// Runs the twin's loop free-running until it has ticked `ticks` times, then stops it.
unsigned long long runFor(LoopService& service, unsigned long long ticks) {
    std::thread worker([&] { service.run(); });
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration<double>(60.0 * ballplate::testing::timeScale());
    while (service.ticks() < ticks && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    service.stop();
    worker.join();
    return service.ticks();
}

TEST(TelemetryStream, EveryTickArrivesAsOneJsonDatagramWithItsFields) {
    asio::io_context io;
    asio::ip::udp::socket listener(io, {asio::ip::make_address("127.0.0.1"), 0});
    const unsigned short port = listener.local_endpoint().port();
    auto stream = std::make_shared<TelemetryStream>(StreamTarget{"127.0.0.1", port});
    LoopService service(twinLoop(), LoopSettings::forRig(shippedRig()));
    service.setStream(stream);
    const auto ticks = runFor(service, 60);
    ASSERT_GE(ticks, 60u);

    listener.non_blocking(true);
    std::vector<nlohmann::json> received;
    char buffer[4096];
    for (;;) {
        boost::system::error_code error;
        const std::size_t n = listener.receive(asio::buffer(buffer), 0, error);
        if (error)
            break;
        received.push_back(nlohmann::json::parse(std::string(buffer, n)));
    }
    // One datagram per tick, none lost on the loopback.
    EXPECT_EQ(received.size(), ticks);
    EXPECT_EQ(stream->sent(), ticks);
    double previous = -1.0;
    for (const auto& tick : received) {
        for (const char* key :
             {"timestamp", "ball_x_m", "ball_y_m", "setpoint_x_m", "tilt_alpha_rad",
              "tilt_beta_rad", "pulse1_us", "pulse2_us", "pulse3_us", "total_s", "end_to_end_s"})
            ASSERT_TRUE(tick.contains(key) && tick[key].is_number()) << key << ": " << tick;
        EXPECT_GT(tick["timestamp"].get<double>(), previous);  // the loop's clock, in order
        previous = tick["timestamp"].get<double>();
        EXPECT_EQ(tick["mode"], "balance");
        EXPECT_GT(tick["pulse1_us"].get<double>(), 500.0);
    }
    // 30 frames a second of twin time: the stamps step by the frame period.
    EXPECT_NEAR(
        (received.back()["timestamp"].get<double>() - received.front()["timestamp"].get<double>()) /
            static_cast<double>(received.size() - 1),
        1.0 / 30.0, 1e-6);
}

// Nothing listening: every tick is still tried once and the loop carries on at its own pace;
// a send never blocks (the socket is non-blocking), so a lost datagram costs nothing.
TEST(TelemetryStream, NothingListeningDoesNotHoldTheLoop) {
    asio::io_context io;
    unsigned short closed = 0;
    {
        asio::ip::udp::socket probe(io, {asio::ip::make_address("127.0.0.1"), 0});
        closed = probe.local_endpoint().port();
    }  // the port is free again: nothing listens there
    auto stream = std::make_shared<TelemetryStream>(StreamTarget{"127.0.0.1", closed});
    LoopService service(twinLoop(), LoopSettings::forRig(shippedRig()));
    service.setStream(stream);
    const auto ticks = runFor(service, 60);
    ASSERT_GE(ticks, 60u);
    EXPECT_EQ(stream->sent() + stream->failed(), ticks);
}

TEST(TelemetryStream, TargetsAreHostAndPort) {
    EXPECT_EQ(StreamTarget::parse("127.0.0.1:9870").port, 9870);
    EXPECT_EQ(StreamTarget::parse("127.0.0.1:9870").host, "127.0.0.1");
    EXPECT_THROW(StreamTarget::parse("127.0.0.1"), config::ConfigError);
    EXPECT_THROW(StreamTarget::parse("127.0.0.1:70000"), config::ConfigError);
    EXPECT_THROW(StreamTarget::parse(":9870"), config::ConfigError);
    EXPECT_THROW(TelemetryStream(StreamTarget{"not-an-address", 9870}), config::ConfigError);
}

}  // namespace
}  // namespace ballplate::pipeline
