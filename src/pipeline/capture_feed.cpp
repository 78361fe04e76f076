#include "ballplate/pipeline/capture_feed.hpp"

#include <thread>

namespace ballplate::pipeline {

CaptureFeed::CaptureFeed(const std::string& source, int width, int height, double fps,
                         double playbackFps)
    : source_(std::make_unique<vision::FrameSource>(source, width, height, fps)),
      name_(source),
      camera_(source_->isCamera()),
      frameS_(1.0 /
              (source_->obtainedFps() > 0 && !camera_ ? source_->obtainedFps() : playbackFps)),
      start_(std::chrono::steady_clock::now()) {}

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
        frame->exposureS = frame->availableS;  // unknown; the latency setting covers it
    } else {
        frame->exposureS = frame->availableS = index_ * frameS_;
    }
    ++index_;
    return true;
}

}  // namespace ballplate::pipeline
