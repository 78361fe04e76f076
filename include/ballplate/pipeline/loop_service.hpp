#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ballplate/common/latest_mailbox.hpp"
#include "ballplate/pipeline/control_loop.hpp"
#include "ballplate/pipeline/telemetry_recorder.hpp"
#include "ballplate/pipeline/telemetry_stream.hpp"

namespace ballplate::pipeline {

/// The loop as another thread sees it: settings go in through a ParameterBox (copied once per
/// tick), snapshots come out through a latest-wins mailbox, and one-shot requests (push the
/// ball, switch the feed, load a calibration) queue up and run on the loop's thread between
/// ticks. run() is the loop's thread body; everything else is safe from any thread.
class LoopService {
  public:
    using Request = std::function<void(ControlLoop&)>;

    using FeedFactory = std::function<std::unique_ptr<FrameFeed>()>;

    /// `fallback` makes the feed used when the current one fails or ends (the twin).
    LoopService(std::unique_ptr<ControlLoop> loop, const LoopSettings& initial,
                FeedFactory fallback = {});

    /// Ticks until stop(): then levels the plate and stops the rigs. A feed that fails or ends
    /// is reported (takeError) and replaced by the fallback, unless a real rig is attached:
    /// then the loop raises a fault, levels that plate and holds it, with no feed. The loop
    /// itself never ends early.
    void run();
    /// The E-stop of this loop alone, from any thread: its seat's stop (the rig's stop byte)
    /// goes out now, and the loop holds the plate level from its next tick until cleared.
    /// (The window's STOP goes to every seat through safety::Supervisor::stopAll.)
    safety::StopOutcome stopNow(const std::string& why) { return seat_->stop(why); }
    /// Asks run() to finish after the current tick.
    void stop() { stop_ = true; }
    /// True while run() is ticking.
    bool running() const { return running_; }

    /// Where the operator's settings go (copied by the loop once per tick).
    ParameterBox<LoopSettings>& settings() { return settings_; }
    /// Where each tick's snapshot comes out (latest wins).
    LatestMailbox<LoopSnapshot>& snapshots() { return snapshots_; }
    /// Runs `request` on the loop's thread before the next tick.
    void post(Request request);
    /// Records every tick from now on (null: stop recording).
    void setRecorder(std::shared_ptr<TelemetryRecorder> recorder);
    /// Streams every tick over UDP from now on (null: stop streaming).
    void setStream(std::shared_ptr<TelemetryStream> stream);
    /// The most recent feed or request failure, and clears it.
    std::string takeError();
    /// Ticks run so far.
    unsigned long long ticks() const { return ticks_; }
    /// The loop itself, only while run() is not running (before start or after stop).
    ControlLoop& loop() { return *loop_; }

  private:
    void runRequests();
    void reportError(const std::string& error);
    void replaceFailedFeed(const std::string& why);

    std::unique_ptr<ControlLoop> loop_;
    std::shared_ptr<safety::Seat> seat_;  // the loop's, kept to reach it while run() has the loop
    FeedFactory fallback_;
    ParameterBox<LoopSettings> settings_;
    LatestMailbox<LoopSnapshot> snapshots_;
    std::mutex mutex_;
    std::vector<Request> requests_;
    std::string error_;
    std::shared_ptr<TelemetryRecorder> recorder_;
    std::shared_ptr<TelemetryStream> stream_;
    std::atomic<bool> stop_{false};
    std::atomic<bool> running_{false};
    std::atomic<unsigned long long> ticks_{0};
};

}  // namespace ballplate::pipeline
