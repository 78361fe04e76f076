#pragma once

// Helpers the vision files share (not part of the public API).

#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <string>

namespace ballplate::vision::detail {

/// Opens an OpenCV YAML file for reading; throws config::ConfigError naming the file if it is
/// missing or unreadable.
cv::FileStorage openYamlForReading(const std::string& path);

/// Today's date as YYYY-MM-DD (UTC), for the files a calibration writes.
std::string todayIso();

}  // namespace ballplate::vision::detail
