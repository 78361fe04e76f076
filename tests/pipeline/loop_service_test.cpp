#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "../test_paths.hpp"
#include "../test_time.hpp"
#include "ballplate/pipeline/capture_feed.hpp"
#include "ballplate/pipeline/loop_service.hpp"
#include "loop_fixture.hpp"

namespace ballplate::pipeline {
namespace {

using namespace testing_support;
namespace fs = std::filesystem;

template <typename Predicate>
bool waitFor(Predicate done, double seconds) {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration<double>(seconds * ballplate::testing::timeScale());
    while (std::chrono::steady_clock::now() < until) {
        if (done())
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return done();
}

// Settings set from another thread are what the loop runs with, and the snapshots it posts show
// them; stopping levels the plate.
TEST(LoopService, AppliesSettingsFromAnotherThreadAndLevelsOnStop) {
    auto loop = twinLoop();
    ControlLoop* raw = loop.get();
    LoopService service(std::move(loop), LoopSettings{});
    std::thread worker([&] { service.run(); });
    LoopSettings manual;
    manual.mode = LoopMode::Manual;
    manual.manualTilt = {degToRad(7.0), 0.0};
    service.settings().set(manual);
    double alphaDeg = 0.0;
    const bool reached = waitFor(
        [&] {
            auto s = service.snapshots().take();
            if (s && s->mode == LoopMode::Manual)
                alphaDeg = radToDeg(s->twinPlateTilt.alphaRad);
            return std::abs(alphaDeg - 7.0) < 0.5;  // ticks and dead band
        },
        20.0);
    if (!reached) {
        service.stop();
        worker.join();
        FAIL() << "plate at " << alphaDeg << " deg";
    }
    service.stop();
    worker.join();
    EXPECT_FALSE(service.running());
    const auto& pose = raw->twinFeed()->twin().platePose();
    EXPECT_LT(radToDeg(std::hypot(pose.alphaRad, pose.betaRad)), 0.3);
}

// A recording that ends (or a camera that fails) is reported, and the loop carries on with the
// fallback feed instead of stopping.
TEST(LoopService, FallsBackToTheTwinWhenTheFeedEnds) {
    const fs::path folder = ballplate::testing::scratchFolder("ballplate_feed_end");
    writeTwinFrames(folder, 3);
    const auto rig = shippedRig();
    const auto assets = shippedAssets();
    auto loop = std::make_unique<ControlLoop>(
        rig, assets.board, assets.camera,
        std::make_unique<CaptureFeed>(folder.string(), 0, 0, 0, 200.0));
    LoopService service(std::move(loop), LoopSettings{},
                        [&] { return makeTwinFeed(rig, assets, 0.0); });
    std::thread worker([&] { service.run(); });
    std::string error;
    ASSERT_TRUE(waitFor(
        [&] {
            if (error.empty())
                error = service.takeError();
            auto s = service.snapshots().take();
            return !error.empty() && s && s->source == "digital twin";
        },
        20.0));
    EXPECT_NE(error.find("ended"), std::string::npos) << error;
    service.stop();
    worker.join();
    fs::remove_all(folder);
}

TEST(LoopService, RequestsRunOnTheLoopThread) {
    auto loop = twinLoop();
    LoopService service(std::move(loop), LoopSettings{});
    std::thread worker([&] { service.run(); });
    std::thread::id ranOn;
    std::atomic<bool> ran{false};
    service.post([&](ControlLoop& l) {
        ranOn = std::this_thread::get_id();
        l.twinFeed()->placeBall(0.1, 0.0);
        ran = true;
    });
    ASSERT_TRUE(waitFor([&] { return ran.load(); }, 10.0));
    EXPECT_EQ(ranOn, worker.get_id());
    service.post([](ControlLoop&) { throw std::runtime_error("no such thing"); });
    ASSERT_TRUE(waitFor([&] { return service.ticks() > 5; }, 10.0));
    std::string error;
    ASSERT_TRUE(waitFor([&] { return !(error = service.takeError()).empty(); }, 10.0));
    EXPECT_EQ(error, "no such thing");
    service.stop();
    worker.join();
}

}  // namespace
}  // namespace ballplate::pipeline
