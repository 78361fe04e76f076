#pragma once

#include <chrono>
#include <memory>

#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/vision/frame_source.hpp"

namespace ballplate::pipeline {

/// A real camera, a video file or an image folder as the loop's feed. A camera is timed by the
/// wall clock; a recording plays at its own frame rate (or `playbackFps` if it has none), so
/// the loop sees it as it was filmed.
class CaptureFeed : public FrameFeed {
  public:
    /// Opens `source` as vision::FrameSource does; throws config::ConfigError if it cannot.
    CaptureFeed(const std::string& source, int width = 0, int height = 0, double fps = 0,
                double playbackFps = 30.0);

    bool next(Frame* frame) override;
    std::string name() const override { return name_; }
    FeedKind kind() const override { return camera_ ? FeedKind::Camera : FeedKind::Recording; }
    /// The frame size the source really delivers.
    cv::Size obtainedSize() const { return source_->obtainedSize(); }

  private:
    std::unique_ptr<vision::FrameSource> source_;
    std::string name_;
    bool camera_;
    double frameS_;
    long index_ = 0;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace ballplate::pipeline
