#include "file_helpers.hpp"

#include <ctime>
#include <fstream>

#include "ballplate/config/json_fields.hpp"

namespace ballplate::vision::detail {

cv::FileStorage openYamlForReading(const std::string& path) {
    if (!std::ifstream(path).good())
        throw config::ConfigError(path + ": cannot open file");
    cv::FileStorage fs;
    try {
        fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    } catch (const cv::Exception&) {
        throw config::ConfigError(path + ": not a readable OpenCV YAML file");
    }
    if (!fs.isOpened())
        throw config::ConfigError(path + ": not a readable OpenCV YAML file");
    return fs;
}

std::string todayIso() {
    const std::time_t now = std::time(nullptr);
    char text[16];
    std::strftime(text, sizeof text, "%Y-%m-%d", std::gmtime(&now));
    return text;
}

}  // namespace ballplate::vision::detail
