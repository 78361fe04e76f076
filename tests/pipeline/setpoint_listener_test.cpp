// Setpoints from outside as JSON datagrams over UDP, sent here through a real socket on the
// loopback: the listener reads them without waiting, counts and ignores bad ones, holds the
// last point when they stop, and the loop takes its fixed setpoint from them.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cmath>
#include <thread>

#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/setpoint_listener.hpp"
#include "loop_fixture.hpp"

namespace ballplate::pipeline {
namespace {

using namespace testing_support;
namespace asio = boost::asio;

// Sends datagrams to a listener on the loopback.
class Sender {
  public:
    explicit Sender(unsigned short port) : to_(asio::ip::make_address("127.0.0.1"), port) {
        socket_.open(asio::ip::udp::v4());
    }
    void send(const std::string& datagram) { socket_.send_to(asio::buffer(datagram), to_); }

  private:
    asio::io_context io_;
    asio::ip::udp::socket socket_{io_};
    asio::ip::udp::endpoint to_;
};

// Polls until `count` datagrams (good and bad) have been read: the loopback hands a datagram
// over within the send, so this returns at once unless the machine is very busy.
void pollUntil(SetpointListener& listener, unsigned long long count, double nowS) {
    for (int i = 0; i < 10000 && listener.received() + listener.bad() < count; ++i) {
        listener.poll(nowS);
        if (listener.received() + listener.bad() < count)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
}

TEST(SetpointListener, AddressesAreAPortOrAHostAndPort) {
    EXPECT_EQ(ListenAddress::parse("9871").text(), "127.0.0.1:9871");
    EXPECT_EQ(ListenAddress::parse("0.0.0.0:5000").text(), "0.0.0.0:5000");
    EXPECT_EQ(ListenAddress::parse("0").port, 0);
    for (const char* bad : {"", ":9871", "70000", "port", "127.0.0.1:", "12.5"})
        EXPECT_THROW(ListenAddress::parse(bad), config::ConfigError) << bad;
    EXPECT_THROW(SetpointListener(ListenAddress{"not-an-ip", 0}, 0.15), config::ConfigError);
}

TEST(SetpointListener, ADatagramIsAPointOnThePlateOrSaysWhyNot) {
    const auto good = parseSetpointDatagram(R"({"x_m": 0.03, "y_m": -0.02})", 0.15);
    ASSERT_TRUE(good.point);
    EXPECT_DOUBLE_EQ(good.point->xM, 0.03);
    EXPECT_DOUBLE_EQ(good.point->yM, -0.02);
    EXPECT_EQ(parseSetpointDatagram("x=3", 0.15).problem, "not a JSON object");
    EXPECT_EQ(parseSetpointDatagram("[0.03, 0.02]", 0.15).problem, "not a JSON object");
    EXPECT_NE(parseSetpointDatagram(R"({"x_m": 0.03})", 0.15).problem.find("y_m"),
              std::string::npos);
    EXPECT_NE(parseSetpointDatagram(R"({"x_m": "0.03", "y_m": 0})", 0.15).problem.find("x_m"),
              std::string::npos);
    EXPECT_NE(
        parseSetpointDatagram(R"({"x_m": 0.2, "y_m": 0})", 0.15).problem.find("off the plate"),
        std::string::npos);
    EXPECT_FALSE(parseSetpointDatagram(R"({"x_m": 1e999, "y_m": 0})", 0.15).point);
}

// Through a real socket: good points are taken in order, bad datagrams (not JSON, no numbers,
// off the plate, too long) are counted and change nothing, and half a second of silence makes
// the stream stale while it holds its last point.
TEST(SetpointListener, TakesGoodPointsCountsBadOnesAndHoldsTheLastWhenStale) {
    SetpointListener listener(ListenAddress{"127.0.0.1", 0}, 0.15);
    ASSERT_NE(listener.address().port, 0);
    EXPECT_TRUE(listener.stale(0.0));
    EXPECT_NE(listener.describe(0.0).find("none yet"), std::string::npos);
    Sender sender(listener.address().port);
    sender.send(R"({"x_m": 0.01, "y_m": 0.02})");
    sender.send("garbage");
    sender.send(R"({"x_m": 0.5, "y_m": 0})");
    sender.send(std::string(3000, ' '));
    sender.send(R"({"x_m": -0.04, "y_m": 0.03, "note": "extra keys are fine"})");
    pollUntil(listener, 5, 1.0);
    EXPECT_EQ(listener.received(), 2u);
    EXPECT_EQ(listener.bad(), 3u);
    ASSERT_TRUE(listener.latest());
    EXPECT_DOUBLE_EQ(listener.latest()->xM, -0.04);
    EXPECT_DOUBLE_EQ(listener.latest()->yM, 0.03);
    EXPECT_FALSE(listener.stale(1.0 + 0.49));
    EXPECT_TRUE(listener.stale(1.0 + 0.51));
    EXPECT_DOUBLE_EQ(listener.latest()->xM, -0.04);  // held
    const std::string said = listener.describe(1.6);
    EXPECT_NE(said.find("2 points, 3 bad"), std::string::npos) << said;
    EXPECT_NE(said.find("stale"), std::string::npos) << said;
    // A second listener cannot take the same port.
    EXPECT_THROW(SetpointListener(listener.address(), 0.15), config::ConfigError);
}

// The loop on the twin takes its fixed setpoint from the datagrams: the ball goes where they
// say, the snapshot says where the setpoints come from, and a path the operator chose is not
// overridden.
TEST(SetpointListener, TheLoopFollowsSetpointsFromUdp) {
    auto loop = twinLoop();
    auto listener = std::make_shared<SetpointListener>(ListenAddress{"127.0.0.1", 0}, 0.15);
    Sender sender(listener->address().port);
    loop->listenForSetpoints(listener);
    const LoopSettings settings = LoopSettings::forRig(shippedRig());
    runTicks(*loop, settings, 30);  // the ball settles at the centre first
    sender.send(R"({"x_m": 0.04, "y_m": -0.03})");
    // Four seconds of twin time (the loop reads the socket on every tick).
    const LoopSnapshot s = runTicks(*loop, settings, 120);
    EXPECT_NEAR(s.setpoint.xM, 0.04, 1e-12);
    EXPECT_NEAR(s.setpoint.yM, -0.03, 1e-12);
    EXPECT_NEAR(s.twinBallXM, 0.04, 0.005);
    EXPECT_NEAR(s.twinBallYM, -0.03, 0.005);
    EXPECT_EQ(s.setpointSource.rfind("UDP 127.0.0.1:", 0), 0u) << s.setpointSource;
    EXPECT_NE(s.setpointSource.find("stale"), std::string::npos) << s.setpointSource;

    LoopSettings circle = settings;
    circle.target.trajectory =
        control::TrajectorySpec{control::TrajectoryKind::Circle, 0, 0, 0.05, 8.0};
    sender.send(R"({"x_m": -0.05, "y_m": 0.05})");
    const LoopSnapshot onPath = runTicks(*loop, circle, 10);
    EXPECT_NEAR(std::hypot(onPath.setpoint.xM, onPath.setpoint.yM), 0.05, 1e-9);

    loop->listenForSetpoints(nullptr);
    const LoopSnapshot own = runTicks(*loop, settings, 2);
    EXPECT_TRUE(own.setpointSource.empty());
    EXPECT_NEAR(own.setpoint.xM, settings.target.point.xM, 1e-12);
}

}  // namespace
}  // namespace ballplate::pipeline
