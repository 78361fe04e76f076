#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace ballplate::pipeline {

/// One camera frame and its times on the loop's clock.
struct Frame {
    cv::Mat image;            ///< 8-bit BGR
    double exposureS = 0.0;   ///< when the light was captured
    double availableS = 0.0;  ///< when the loop got it
};

/// What kind of source frames come from; also the operator's choice of source.
enum class FeedKind {
    Twin,       ///< the digital twin's rendered camera
    Camera,     ///< a real camera
    Recording,  ///< a video file or an image folder, played back
};

/// The word files use for `kind`: "twin", "camera" or "video".
inline const char* feedKindName(FeedKind kind) {
    switch (kind) {
        case FeedKind::Camera:
            return "camera";
        case FeedKind::Recording:
            return "video";
        case FeedKind::Twin:
            break;
    }
    return "twin";
}

/// Where the loop's frames come from; next() paces the loop (it waits for the frame).
class FrameFeed {
  public:
    virtual ~FrameFeed() = default;
    /// The next frame; false at the end of a recording. Throws config::ConfigError when the
    /// source fails (an unplugged camera).
    virtual bool next(Frame* frame) = 0;
    /// For people: "digital twin", "camera 0", a file name.
    virtual std::string name() const = 0;
    /// For code: what the frames are.
    virtual FeedKind kind() const = 0;
};

}  // namespace ballplate::pipeline
