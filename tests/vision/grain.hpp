#pragma once

#include <opencv2/core.hpp>

namespace ballplate::vision::testing_support {

/// `image` (8-bit, three channels) with Gaussian grey noise of `sigmaLevels` drawn from
/// `random` added to each channel, clipped to 0–255: a sensor's grain on a clean frame.
inline cv::Mat withGrain(const cv::Mat& image, double sigmaLevels, cv::RNG& random) {
    cv::Mat grain(image.size(), CV_16SC3), wide, grainy;
    random.fill(grain, cv::RNG::NORMAL, 0, sigmaLevels);
    image.convertTo(wide, CV_16SC3);
    cv::Mat(wide + grain).convertTo(grainy, CV_8UC3);
    return grainy;
}

}  // namespace ballplate::vision::testing_support
