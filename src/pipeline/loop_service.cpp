#include "ballplate/pipeline/loop_service.hpp"

#include <chrono>
#include <thread>

namespace ballplate::pipeline {

LoopService::LoopService(std::unique_ptr<ControlLoop> loop, const LoopSettings& initial,
                         FeedFactory fallback)
    : loop_(std::move(loop)),
      seat_(loop_->seat()),
      fallback_(std::move(fallback)),
      settings_(initial) {}

void LoopService::post(Request request) {
    std::lock_guard<std::mutex> lock(mutex_);
    requests_.push_back(std::move(request));
}

void LoopService::setRecorder(std::shared_ptr<TelemetryRecorder> recorder) {
    std::lock_guard<std::mutex> lock(mutex_);
    recorder_ = std::move(recorder);
}

void LoopService::setStream(std::shared_ptr<TelemetryStream> stream) {
    std::lock_guard<std::mutex> lock(mutex_);
    stream_ = std::move(stream);
}

std::string LoopService::takeError() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(error_, {});
}

void LoopService::reportError(const std::string& error) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = error;
}

void LoopService::runRequests() {
    std::vector<Request> pending;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        pending.swap(requests_);
    }
    for (auto& request : pending) {
        try {
            request(*loop_);
        } catch (const std::exception& e) {
            reportError(e.what());
        } catch (...) {
            reportError("a request to the loop failed on an unknown error");
        }
    }
}

void LoopService::replaceFailedFeed(const std::string& why) {
    if (loop_->attachedRig()) {
        // A real plate must never balance the twin's ball: stop it, level and hold it.
        const std::string fault =
            why + ": the real plate is levelled and held, the controller is off";
        reportError(fault);
        loop_->raiseFault(fault);
        loop_->setFeed(nullptr);
        loop_->holdLevel();
        return;
    }
    reportError(why);
    try {
        loop_->setFeed(fallback_ ? fallback_() : nullptr);
    } catch (const std::exception& e) {
        reportError(why + "; the fallback failed too: " + e.what());
        loop_->setFeed(nullptr);
    }
}

void LoopService::run() {
    running_ = true;
    while (!stop_) {
        runRequests();
        try {
            std::optional<LoopSnapshot> snapshot = loop_->tick(settings_.get());
            if (snapshot) {
                ++ticks_;
                std::shared_ptr<TelemetryRecorder> recorder;
                std::shared_ptr<TelemetryStream> stream;
                {
                    std::lock_guard<std::mutex> lock(mutex_);
                    recorder = recorder_;
                    stream = stream_;
                }
                if (recorder)
                    recorder->record(*snapshot);
                if (stream)
                    stream->send(*snapshot);
                snapshots_.post(std::move(*snapshot));
            } else if (loop_->hasFeed()) {
                replaceFailedFeed(loop_->feedName() + " ended");
            } else {
                loop_->holdLevel();  // nothing to watch: a real plate stays level, fed
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            }
        } catch (const std::exception& e) {
            replaceFailedFeed(e.what());
        } catch (...) {  // the thread's root: nothing ends the loop silently
            replaceFailedFeed("the loop stopped on an unknown error");
        }
    }
    runRequests();
    try {
        loop_->levelAndStop();
    } catch (const std::exception& e) {
        reportError(e.what());
    }
    running_ = false;
}

}  // namespace ballplate::pipeline
