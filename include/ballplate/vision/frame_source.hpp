#pragma once

#include <array>
#include <string_view>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ballplate/vision/frame_reader.hpp"

namespace ballplate::vision {

/// The image files a folder source reads, lower case (a file's extension matches in any case).
inline constexpr std::array<std::string_view, 6> kImageExtensions = {".png", ".jpg", ".jpeg",
                                                                     ".bmp", ".tif", ".tiff"};
/// kImageExtensions for people: ".png, .jpg, …".
std::string imageExtensionList();

/// Camera frames from "camera:N" (a camera by index), a video file, or a folder of images (read
/// in file-name order). Every failure is a config::ConfigError that says which source and why.
class FrameSource : public FrameReader {
  public:
    /// Opens `source`; a camera is asked for `width` × `height` at `fps` (0: its defaults).
    explicit FrameSource(const std::string& source, int width = 0, int height = 0, double fps = 0);
    ~FrameSource();

    /// The next frame; false at the end of a file or folder. A camera that stops delivering is
    /// an error, not an end.
    bool next(cv::Mat* frame) override;
    /// What the camera actually gave (it may not honour the request).
    cv::Size obtainedSize() const override { return obtainedSize_; }
    double obtainedFps() const override { return obtainedFps_; }
    bool isCamera() const { return camera_; }
    /// The capture backend's stamp of the last frame, in seconds (V4L2: the driver's buffer
    /// timestamp, CLOCK_MONOTONIC on Linux, via CAP_PROP_POS_MSEC); nothing if it gave none.
    std::optional<double> lastStampS() const { return lastStampS_; }

  private:
    std::string source_;
    bool camera_ = false;
    cv::VideoCapture capture_;
    std::vector<std::string> files_;
    std::size_t index_ = 0;
    cv::Size obtainedSize_;
    double obtainedFps_ = 0.0;
    std::optional<double> lastStampS_;
};

}  // namespace ballplate::vision
