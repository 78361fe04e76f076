#include "ballplate/pipeline/capture_feed.hpp"

#include <cmath>
#include <stdexcept>
#include <thread>

namespace ballplate::pipeline {

FrameExposure exposureOf(double arrivalS, std::optional<double> stampMonotonicS,
                         double loopStartMonotonicS, double captureLatencyS) {
    // A stamp on another clock (some drivers use the wall clock) or from a frame long gone
    // would mislead the estimator more than no stamp at all.
    constexpr double kMaxStampAgeS = 0.5;
    if (stampMonotonicS) {
        const double stampS = *stampMonotonicS - loopStartMonotonicS;
        if (stampS <= arrivalS && arrivalS - stampS <= kMaxStampAgeS)
            return {stampS, true};
    }
    return {arrivalS - captureLatencyS, false};
}

CaptureFeed::CaptureFeed(const std::string& source, int width, int height, double fps,
                         double playbackFps)
    : source_(std::make_unique<vision::FrameSource>(source, width, height, fps)),
      name_(source),
      camera_(source_->isCamera()),
      frameS_(1.0 /
              (source_->obtainedFps() > 0 && !camera_ ? source_->obtainedFps() : playbackFps)),
      start_(std::chrono::steady_clock::now()) {}

void CaptureFeed::setCaptureLatencyS(double latencyS) {
    if (!std::isfinite(latencyS) || latencyS < 0.0 || latencyS > 1.0)
        throw std::invalid_argument("capture latency must be 0..1 s");
    captureLatencyS_ = latencyS;
}

bool CaptureFeed::next(Frame* frame) {
    using Seconds = std::chrono::duration<double>;
    if (!camera_) {  // a recording keeps its frame rate
        std::this_thread::sleep_until(
            start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         Seconds(index_ * frameS_)));
    }
    cv::Mat image;
    if (!source_->next(&image))
        return false;
    frame->image = image.clone();  // capture may reuse its buffer; the GUI holds this one
    if (camera_) {
        frame->availableS = Seconds(std::chrono::steady_clock::now() - start_).count();
        // steady_clock is CLOCK_MONOTONIC on Linux, the clock V4L2 stamps buffers with.
        const FrameExposure exposure =
            exposureOf(frame->availableS, source_->lastStampS(),
                       Seconds(start_.time_since_epoch()).count(), captureLatencyS_);
        frame->exposureS = exposure.exposureS;
    } else {
        frame->exposureS = frame->availableS = index_ * frameS_;
    }
    ++index_;
    return true;
}

}  // namespace ballplate::pipeline
