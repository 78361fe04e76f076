#include "ballplate/vision/frame_source.hpp"

#include <cmath>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::vision {

std::string imageExtensionList() {
    std::string list;
    for (std::string_view ext : kImageExtensions)
        list += (list.empty() ? "" : ", ") + std::string(ext);
    return list;
}

FrameSource::FrameSource(const std::string& source, int width, int height, double fps)
    : source_(source) {
    namespace fs = std::filesystem;
    if (source.rfind("camera:", 0) == 0) {
        camera_ = true;
        int index = -1;
        try {
            index = std::stoi(source.substr(7));
        } catch (const std::exception&) {
            throw config::ConfigError(source + ": a camera is named camera:N with N its index");
        }
        // A USB camera on Linux is a V4L2 device; any other backend would be asked too (the
        // gPhoto2 one scans the USB bus for still cameras, slowly, and leaks while it does).
        if (!capture_.open(index, cv::CAP_V4L2)) {
            throw config::ConfigError(source + ": cannot open camera " + std::to_string(index) +
                                      " (unplugged, or in use by another program?)");
        }
        if (width > 0)
            capture_.set(cv::CAP_PROP_FRAME_WIDTH, width);
        if (height > 0)
            capture_.set(cv::CAP_PROP_FRAME_HEIGHT, height);
        if (fps > 0)
            capture_.set(cv::CAP_PROP_FPS, fps);
        obtainedSize_ = {static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)),
                         static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT))};
        obtainedFps_ = capture_.get(cv::CAP_PROP_FPS);
        return;
    }
    if (fs::is_directory(source)) {
        for (const auto& entry : fs::directory_iterator(source)) {
            std::string ext = entry.path().extension().string();
            std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
            if (std::find(kImageExtensions.begin(), kImageExtensions.end(), ext) !=
                kImageExtensions.end())
                files_.push_back(entry.path().string());
        }
        std::sort(files_.begin(), files_.end());
        if (files_.empty())
            throw config::ConfigError(source + ": no images (" + imageExtensionList() +
                                      ") in this folder");
        return;
    }
    if (!fs::exists(source))
        throw config::ConfigError(source + ": no such file or folder");
    if (!capture_.open(source))
        throw config::ConfigError(source + ": cannot be read as a video");
    obtainedFps_ = capture_.get(cv::CAP_PROP_FPS);
}

FrameSource::~FrameSource() = default;

bool FrameSource::next(cv::Mat* frame) {
    if (capture_.isOpened()) {
        if (capture_.read(*frame) && !frame->empty()) {
            obtainedSize_ = frame->size();
            if (camera_) {
                const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
                lastStampS_ =
                    ms > 0.0 && std::isfinite(ms) ? std::optional(ms / 1000.0) : std::nullopt;
            }
            return true;
        }
        if (camera_)
            throw config::ConfigError(source_ + ": the camera stopped delivering frames");
        return false;
    }
    if (index_ >= files_.size())
        return false;
    try {
        *frame = cv::imread(files_[index_], cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {
        // OpenCV refuses a header claiming more than its pixel limit (2^30) with an assertion.
        throw config::ConfigError(files_[index_] +
                                  ": not a readable image (its header claims an image too large "
                                  "to decode)");
    }
    if (frame->empty())
        throw config::ConfigError(files_[index_] + ": not a readable image");
    obtainedSize_ = frame->size();
    ++index_;
    return true;
}

}  // namespace ballplate::vision
