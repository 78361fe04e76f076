// The loop's safety paths against the real firmware on the simulated Uno: whatever fails, the
// real plate ends level with the controller off and the reason told.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "../pipeline/loop_fixture.hpp"
#include "ballplate/common/event_log.hpp"
#include "ballplate/pipeline/capture_feed.hpp"
#include "ballplate/pipeline/loop_service.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "ballplate/safety/arming.hpp"
#include "plate_on_the_uno.hpp"
#include "simulated_uno.hpp"
#include "stable_port.hpp"

namespace ballplate::hil {
namespace {

using namespace std::chrono_literals;
using namespace pipeline;
using namespace pipeline::testing_support;
namespace fs = std::filesystem;
constexpr double kTickUs = 1e6 * 122 / 25e6;

// What a failing wait shows of the link.
std::string describeLink(const rig::RigHealth& h) {
    return "connected " + std::to_string(h.connected) + ", resets " + std::to_string(h.resets) +
           ", reconnects " + std::to_string(h.reconnects) + ", misses " + std::to_string(h.misses) +
           ", sent " + std::to_string(h.setpointsSent) + ", error '" + h.lastError + "'";
}

// The firmware's level pulse of servo `leg` (its neutral, from the rig file).
double levelUs(const config::RigConfig& rig, int leg) {
    const auto level = rig.reachableTilt().solve({});
    return rig.servoMap().pulseUsFor(leg, level.value().servoRad[leg]).value();
}

std::unique_ptr<rig::SerialRig> connectedRig(SimulatedUno& uno) {
    rig::SerialRigOptions options;
    options.bootWait = 1000ms;
    auto serial = std::make_unique<rig::SerialRig>(uno.portPath(), options);
    if (!serial->activate())
        throw std::runtime_error("no link: " + serial->health().lastError);
    return serial;
}

// A loop whose camera watches the plate the simulated Uno's servos move: the live camera a
// serial rig needs before it may move.
std::unique_ptr<ControlLoop> cameraLoop(SimulatedUno& uno, PlateOnTheUno** camera = nullptr) {
    const auto rig = shippedRig();
    const auto assets = shippedAssets();
    auto feed = std::make_unique<PlateOnTheUno>(uno, rig, twin::TwinParams{}, assets);
    const vision::LevelReference level = feed->levelReference();
    if (camera)
        *camera = feed.get();
    auto loop = std::make_unique<ControlLoop>(rig, assets.board, assets.camera, std::move(feed));
    loop->setLevelReference(level);
    return loop;
}

// A service on its own thread, stopped and joined however the test ends.
class RunningService {
  public:
    explicit RunningService(std::unique_ptr<LoopService> service)
        : service_(std::move(service)), thread_([this] { service_->run(); }) {}
    ~RunningService() {
        service_->stop();
        thread_.join();
    }
    LoopService& operator*() { return *service_; }
    LoopService* operator->() { return service_.get(); }

  private:
    std::unique_ptr<LoopService> service_;
    std::thread thread_;
};

LoopSettings manualTilt(double alphaDeg) {
    LoopSettings s = LoopSettings::forRig(shippedRig());
    s.mode = LoopMode::Manual;
    s.manualTilt = {degToRad(alphaDeg), 0.0};
    return s;
}

// The latest snapshot the service posted, kept across polls.
struct Watcher {
    LoopService& service;
    std::optional<LoopSnapshot> last;
    const LoopSnapshot* poll() {
        if (auto s = service.snapshots().take())
            last = std::move(*s);
        return last ? &*last : nullptr;
    }
};

LoopSettings levelSettings() {
    LoopSettings s = manualTilt(0.0);
    s.mode = LoopMode::Level;
    return s;
}

// The operator's explicit choice after a connect: Level, seen by the loop, then `settings`.
void arm(LoopService& service, Watcher& watch, SimulatedUno& uno, const LoopSettings& settings) {
    service.settings().set(levelSettings());
    ASSERT_TRUE(waitOnUno(uno, 3.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->arming == safety::Arming::Level;
    })) << (watch.last ? watch.last->armingReason : std::string("no snapshot"));
    service.settings().set(settings);
}

// A recording that ends (as a camera that fails would) while the real plate is tilted: the
// twin does not take over, the plate is levelled and held level (fed, so no watchdog alarm),
// and the error says why.
TEST(LoopSafety, AFeedThatFailsWithARealRigLevelsAndHoldsThePlate) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    const auto rig = shippedRig();
    const auto assets = shippedAssets();
    PlateOnTheUno* camera = nullptr;
    auto loop = cameraLoop(uno, &camera);
    camera->failAfter(90);  // 3 s of frames
    loop->attachRig(connectedRig(uno));
    std::atomic<int> fallbacks{0};
    RunningService service(std::make_unique<LoopService>(std::move(loop), levelSettings(), [&] {
        ++fallbacks;
        return makeTwinFeed(rig, assets, 0.0);
    }));
    Watcher watch{*service, {}};
    arm(*service, watch, uno, manualTilt(8.0));
    const int channel = rig.servoMap().calibration(0).channel;
    ASSERT_TRUE(
        waitOnUno(uno, 3.0, [&] { return uno.pca().pulseUs(channel) > levelUs(rig, 0) + 40; }))
        << "servo 1 at " << uno.pca().pulseUs(channel);
    std::string error;
    ASSERT_TRUE(waitOnUno(uno, 10.0, [&] {
        if (error.empty())
            error = service->takeError();
        return !error.empty();
    }));
    EXPECT_NE(error.find("unplugged"), std::string::npos) << error;
    EXPECT_NE(error.find("levelled"), std::string::npos) << error;
    EXPECT_TRUE(waitOnUno(
        uno, 1.0,
        [&] { return std::abs(uno.pca().pulseUs(channel) - levelUs(rig, 0)) < 2 * kTickUs; }))
        << "servo 1 at " << uno.pca().pulseUs(channel);
    std::this_thread::sleep_for(600ms);  // more than the watchdog: still held, not alarmed
    const double heldAt = uno.timeS();
    EXPECT_TRUE(waitOnUno(uno, 0.1, [&] { return uno.timeS() > heldAt + 0.05; }));
    EXPECT_NEAR(uno.pca().pulseUs(channel), levelUs(rig, 0), 2 * kTickUs);
    service->post([](ControlLoop& l) {
        EXPECT_FALSE(l.hasFeed());
        EXPECT_NE(l.fault().find("levelled"), std::string::npos);
        ASSERT_NE(l.attachedRig(), nullptr);
        EXPECT_EQ(l.attachedRig()->health().alarm, 0);
    });
    std::this_thread::sleep_for(100ms);
    EXPECT_EQ(fallbacks.load(), 0);
}

// The firmware restarts mid-session (a reset, a brown-out): the loop sees its boot, turns the
// controller off, plans from neutral, and moves again only once the operator has cleared the
// fault and chosen a mode again.
TEST(LoopSafety, AFirmwareResetStopsTheControllerUntilTheOperatorRestarts) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    auto loop = cameraLoop(uno);
    loop->attachRig(connectedRig(uno));
    RunningService service(std::make_unique<LoopService>(std::move(loop), levelSettings()));
    Watcher watch{*service, {}};
    arm(*service, watch, uno, manualTilt(6.0));
    const auto rig = shippedRig();
    const int channel = rig.servoMap().calibration(0).channel;
    ASSERT_TRUE(
        waitOnUno(uno, 3.0, [&] { return uno.pca().pulseUs(channel) > levelUs(rig, 0) + 30; }));
    uno.reset();
    ASSERT_TRUE(waitOnUno(uno, 5.0,
                          [&] {
                              const LoopSnapshot* s = watch.poll();
                              return s && s->fault.find("restarted") != std::string::npos;
                          }))
        << "fault: '" << (watch.last ? watch.last->fault : std::string("no snapshot"))
        << "', link: " << (watch.last ? describeLink(watch.last->link) : std::string());
    EXPECT_EQ(watch.last->mode, LoopMode::Level);
    EXPECT_TRUE(watch.last->stopped);
    // Manual is still what the settings say, but nothing moves while stopped.
    ASSERT_TRUE(waitOnUno(uno, 2.0, [&] {
        return std::abs(uno.pca().pulseUs(channel) - levelUs(rig, 0)) < 2 * kTickUs;
    }));
    service->post([](ControlLoop& l) { l.clearFault(); });
    std::this_thread::sleep_for(300ms);
    EXPECT_NEAR(uno.pca().pulseUs(channel), levelUs(rig, 0), 2 * kTickUs);  // not re-armed yet
    LoopSettings level = manualTilt(0.0);
    level.mode = LoopMode::Level;
    service->settings().set(level);
    ASSERT_TRUE(waitOnUno(uno, 2.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && !s->stopped && s->fault.empty();
    }));
    service->settings().set(manualTilt(6.0));
    EXPECT_TRUE(
        waitOnUno(uno, 3.0, [&] { return uno.pca().pulseUs(channel) > levelUs(rig, 0) + 30; }));
}

// The USB cable pulled mid-run, and a board plugged in again (or one whose power dipped, which
// re-enumerates the port): the loss is told and the controller goes off; the board that comes
// back is at neutral, and the loop keeps it there until the operator clears and restarts.
TEST(LoopSafety, ALinkLostAndRegainedStopsTheControllerUntilTheOperatorRestarts) {
    StablePort port;
    auto uno = std::make_unique<SimulatedUno>(BALLPLATE_FIRMWARE_ELF);
    std::unique_ptr<SimulatedUno> again;  // outlives the loop, whose camera watches it
    port.pointAt(uno->portPath());
    rig::SerialRigOptions options;
    options.bootWait = 1000ms;
    options.firstBackoff = 100ms;
    options.maxBackoff = 400ms;
    auto serial = std::make_unique<rig::SerialRig>(port.path(), options);
    ASSERT_TRUE(serial->activate()) << serial->health().lastError;
    PlateOnTheUno* camera = nullptr;
    auto loop = cameraLoop(*uno, &camera);
    loop->attachRig(std::move(serial));
    RunningService service(std::make_unique<LoopService>(std::move(loop), levelSettings()));
    Watcher watch{*service, {}};
    arm(*service, watch, *uno, manualTilt(6.0));
    const auto rig = shippedRig();
    const int channel = rig.servoMap().calibration(0).channel;
    ASSERT_TRUE(
        waitOnUno(*uno, 3.0, [&] { return uno->pca().pulseUs(channel) > levelUs(rig, 0) + 30; }));

    port.unplug();
    again = std::make_unique<SimulatedUno>(BALLPLATE_FIRMWARE_ELF);  // not plugged in yet
    camera->watch(*again);
    uno.reset();  // the board is gone: its pseudo-terminal closes under the link
    ASSERT_TRUE(waitOnUno(*again, 5.0,
                          [&] {
                              const LoopSnapshot* s = watch.poll();
                              return s && s->fault.find("link to the firmware was lost") !=
                                              std::string::npos;
                          }))
        << "fault: '" << (watch.last ? watch.last->fault : std::string("no snapshot")) << "'";
    EXPECT_TRUE(watch.last->stopped);
    EXPECT_EQ(watch.last->mode, LoopMode::Level);

    port.pointAt(again->portPath());
    ASSERT_TRUE(waitOnUno(*again, 5.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->link.connected && s->link.reconnects == 1;
    }));
    // Connected again, and still stopped: the new board stays at neutral.
    const double from = again->timeS();
    EXPECT_TRUE(waitOnUno(*again, 1.0, [&] { return again->timeS() > from + 0.8; }));
    EXPECT_NEAR(again->pca().pulseUs(channel), levelUs(rig, 0), 2 * kTickUs);
    ASSERT_TRUE(watch.poll());
    EXPECT_TRUE(watch.last->stopped);
    // Clear, Level, then Manual: it moves again.
    service->post([](ControlLoop& l) { l.clearFault(); });
    LoopSettings level = manualTilt(0.0);
    level.mode = LoopMode::Level;
    service->settings().set(level);
    ASSERT_TRUE(waitOnUno(*again, 2.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && !s->stopped && s->fault.empty();
    }));
    service->settings().set(manualTilt(6.0));
    EXPECT_TRUE(waitOnUno(*again, 3.0,
                          [&] { return again->pca().pulseUs(channel) > levelUs(rig, 0) + 30; }));
}

// The E-stop from another thread: the stop byte reaches the Uno within 20 ms of simulated time;
// the firmware's alarm is shown as the fault, and the loop stops streaming.
TEST(LoopSafety, TheEmergencyStopGoesOutAtOnceAndStopsTheLoop) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    auto loop = cameraLoop(uno);
    loop->attachRig(connectedRig(uno));
    LoopSettings balance = LoopSettings::forRig(shippedRig());
    RunningService service(std::make_unique<LoopService>(std::move(loop), levelSettings()));
    Watcher watch{*service, {}};
    arm(*service, watch, uno, balance);
    ASSERT_TRUE(waitOnUno(uno, 3.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->mode == LoopMode::Balance && s->link.setpointsSent > 20;
    }));
    const double pressedAt = uno.timeS();
    service->stopNow("stopped by the operator (E-stop)");
    ASSERT_TRUE(waitOnUno(uno, 1.0, [&] { return uno.stopByteCycle() != 0; }));
    EXPECT_LT(uno.stopByteCycle() / 16e6 - pressedAt, 0.020);
    ASSERT_TRUE(waitOnUno(uno, 2.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->link.alarm == 2 && s->stopped;
    }));
    EXPECT_NE(watch.last->fault.find("E-stop"), std::string::npos) << watch.last->fault;
    EXPECT_EQ(watch.last->mode, LoopMode::Level);
}

// Balances, then sends the stop byte from elsewhere on the wire (an e-stop box, another
// program on the port) and waits for the loop to show the firmware's alarm 2.
void balanceThenStopFromTheWire(LoopService& service, Watcher& watch, SimulatedUno& uno) {
    arm(service, watch, uno, LoopSettings::forRig(shippedRig()));
    ASSERT_TRUE(waitOnUno(uno, 3.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->mode == LoopMode::Balance && s->link.setpointsSent > 20;
    }));
    const int wire = ::open(uno.portPath().c_str(), O_WRONLY | O_NOCTTY);
    ASSERT_GE(wire, 0);
    const char stop = 0x18;
    const bool written = ::write(wire, &stop, 1) == 1;
    ::close(wire);
    ASSERT_TRUE(written);
    ASSERT_TRUE(waitOnUno(uno, 2.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->fault.find("alarm 2") != std::string::npos;
    }));
}

// A stop byte from elsewhere on the wire (an e-stop box): the firmware refuses the stream with
// error:8; the loop raises the alarm as its fault and turns the controller off, so the
// estimator is not told tilts the firmware refused.
TEST(LoopSafety, AFirmwareAlarmTurnsTheControllerOff) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    auto loop = cameraLoop(uno);
    loop->attachRig(connectedRig(uno));
    RunningService service(std::make_unique<LoopService>(std::move(loop), levelSettings()));
    Watcher watch{*service, {}};
    balanceThenStopFromTheWire(*service, watch, uno);
    if (::testing::Test::HasFatalFailure())
        return;
    EXPECT_EQ(watch.last->mode, LoopMode::Level);
    EXPECT_TRUE(waitOnUno(uno, 2.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->link.refused > 0;
    }));
}

// A fault the loop depends on is on record: the session log has the firmware's alarm with its
// reason, at error level from the safety supervisor, and the rig the loop took before it.
TEST(LoopSafety, AFirmwareAlarmIsInTheSessionLogWithItsReason) {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "ballplate_log_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    const std::filesystem::path folder = pattern;
    common::EventLog& log = common::EventLog::global();
    const std::filesystem::path file = log.openSessionFile(folder);
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    auto loop = cameraLoop(uno);
    loop->attachRig(connectedRig(uno));
    RunningService service(std::make_unique<LoopService>(std::move(loop), levelSettings()));
    Watcher watch{*service, {}};
    balanceThenStopFromTheWire(*service, watch, uno);
    if (::testing::Test::HasFatalFailure())
        return;
    log.closeSessionFile();
    std::ifstream in(file);
    std::string line, alarmLine;
    bool held = false;
    while (std::getline(in, line)) {
        held |=
            line.find(" info safety: control loop holds " + uno.portPath()) != std::string::npos;
        if (line.find(" error safety: control loop: ") != std::string::npos &&
            line.find("-> alarm (") != std::string::npos)
            alarmLine = line;
    }
    EXPECT_TRUE(held) << "the connect is not in " << file;
    ASSERT_FALSE(alarmLine.empty()) << "no alarm in " << file;
    EXPECT_NE(alarmLine.find("alarm 2"), std::string::npos) << alarmLine;
    EXPECT_NE(watch.last->fault.find(alarmLine.substr(alarmLine.find("-> alarm (") + 10, 20)),
              std::string::npos)
        << "the log's reason is the one the window shows: " << alarmLine << " / "
        << watch.last->fault;
    std::filesystem::remove_all(folder);
}

// Servo 1 stays within two PCA9685 ticks of level for `forS` of the Uno's time.
::testing::AssertionResult staysLevel(SimulatedUno& uno, double forS) {
    const auto rig = shippedRig();
    const int channel = rig.servoMap().calibration(0).channel;
    const double until = uno.timeS() + forS;
    while (uno.timeS() < until) {
        const double us = uno.pca().pulseUs(channel);
        if (std::abs(us - levelUs(rig, 0)) > 2 * kTickUs)
            return ::testing::AssertionFailure() << "servo 1 moved to " << us << " us";
        std::this_thread::sleep_for(5ms);
    }
    return ::testing::AssertionSuccess();
}

// Safety rule 1: a real plate never balances the twin's ball. With the twin's camera as the
// source, a serial rig stays level whatever mode is chosen, and the loop says why.
TEST(LoopSafety, ARealRigNeverFollowsTheTwinsCamera) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    auto loop = twinLoop();
    loop->attachRig(connectedRig(uno));
    RunningService service(std::make_unique<LoopService>(std::move(loop), levelSettings()));
    Watcher watch{*service, {}};
    ASSERT_TRUE(waitOnUno(uno, 3.0, [&] {
        const LoopSnapshot* s = watch.poll();
        return s && s->arming == safety::Arming::Level;
    }));
    service->settings().set(manualTilt(6.0));
    EXPECT_TRUE(staysLevel(uno, 1.0));
    ASSERT_TRUE(watch.poll());
    EXPECT_EQ(watch.last->arming, safety::Arming::Disarmed);
    EXPECT_EQ(watch.last->mode, LoopMode::Level);
    EXPECT_NE(watch.last->armingReason.find("live camera"), std::string::npos)
        << watch.last->armingReason;
    service->settings().set(LoopSettings::forRig(shippedRig()));  // Balance
    EXPECT_TRUE(staysLevel(uno, 1.0));
}

// Safety rule 1: attaching a rig, and changing the source under it, levels and disarms it; only
// the operator's Level and then a mode move it again.
TEST(LoopSafety, AttachingARigOrChangingItsSourceLevelsAndDisarmsIt) {
    SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
    const auto rig = shippedRig();
    const int channel = rig.servoMap().calibration(0).channel;
    auto loop = cameraLoop(uno);
    loop->attachRig(connectedRig(uno));
    // Manual 6° was on before the connect: it must not move the plate by itself.
    RunningService service(std::make_unique<LoopService>(std::move(loop), manualTilt(6.0)));
    Watcher watch{*service, {}};
    EXPECT_TRUE(staysLevel(uno, 1.0));
    ASSERT_TRUE(watch.poll());
    EXPECT_EQ(watch.last->arming, safety::Arming::Disarmed);
    EXPECT_NE(watch.last->armingReason.find("connected"), std::string::npos)
        << watch.last->armingReason;
    arm(*service, watch, uno, manualTilt(6.0));
    ASSERT_TRUE(
        waitOnUno(uno, 3.0, [&] { return uno.pca().pulseUs(channel) > levelUs(rig, 0) + 30; }));
    // Made here, as the window opens a camera off the loop's thread: built on it, the loop
    // would stall past the watchdog on a busy machine.
    auto camera = std::make_shared<std::unique_ptr<PlateOnTheUno>>(
        std::make_unique<PlateOnTheUno>(uno, rig, twin::TwinParams{}, shippedAssets()));
    service->post([camera](ControlLoop& l) {
        const vision::LevelReference level = (*camera)->levelReference();
        l.setFeed(std::move(*camera));  // another camera: still a change of source
        l.setLevelReference(level);
    });
    ASSERT_TRUE(waitOnUno(uno, 2.0, [&] {
        return std::abs(uno.pca().pulseUs(channel) - levelUs(rig, 0)) < 2 * kTickUs;
    }));
    EXPECT_TRUE(staysLevel(uno, 0.5));
    ASSERT_TRUE(watch.poll());
    EXPECT_EQ(watch.last->arming, safety::Arming::Disarmed);
    EXPECT_NE(watch.last->armingReason.find("source changed"), std::string::npos)
        << watch.last->armingReason;
}

}  // namespace
}  // namespace ballplate::hil
