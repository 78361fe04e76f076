#pragma once

#include <opencv2/core.hpp>

namespace ballplate::vision {

/// Anything that yields camera frames one after another (a camera, a recording, the twin's
/// rendered camera).
class FrameReader {
  public:
    virtual ~FrameReader() = default;
    /// The next frame; false at the end. A failure is a config::ConfigError naming the source.
    virtual bool next(cv::Mat* frame) = 0;
    /// The frame size the source really delivers.
    virtual cv::Size obtainedSize() const = 0;
    /// Its frame rate (0 if it does not say).
    virtual double obtainedFps() const = 0;
};

}  // namespace ballplate::vision
