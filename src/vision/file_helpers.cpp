#include "file_helpers.hpp"

#include <algorithm>
#include <ctime>
#include <fstream>
#include <sstream>

#include "ballplate/common/small_file.hpp"
#include "ballplate/config/json_fields.hpp"

namespace ballplate::vision::detail {

namespace {

// A calibration or level file is a few KB; a bigger one is not ours.
constexpr std::uintmax_t kMaxYamlBytes = 1 << 20;
// OpenCV's YAML parser recurses once per level and has no limit of its own: a file nested a
// few thousand levels deep overflows the stack. Ours are two levels deep.
constexpr int kMaxYamlDepth = 16;

// The deepest nesting of `text`, by flow brackets and by block indentation (each level
// indents at least one column more, a sequence item's "- " counting as one).
int yamlDepth(const std::string& text) {
    int flow = 0, deepest = 0;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        std::size_t column = 0;
        int dashes = 0;
        while (column < line.size() && (line[column] == ' ' || line[column] == '-')) {
            dashes += line[column] == '-' ? 1 : 0;
            ++column;
        }
        const bool comment = column < line.size() && line[column] == '#';
        if (!comment && column < line.size())
            deepest = std::max(deepest, static_cast<int>(column / 2) + dashes);
        for (std::size_t i = column; i < line.size() && !comment; ++i) {
            if (line[i] == '[' || line[i] == '{')
                deepest = std::max(deepest, ++flow);
            else if ((line[i] == ']' || line[i] == '}') && flow > 0)
                --flow;
        }
    }
    return deepest;
}

}  // namespace

cv::FileStorage openYamlForReading(const std::string& path) {
    // Read as a small regular file first: a FIFO or a device would block OpenCV's open forever.
    const SmallFile file = readSmallFile(path, kMaxYamlBytes);
    switch (file.problem) {
        case SmallFile::Problem::Missing:
        case SmallFile::Problem::Unreadable:
            throw config::ConfigError(path + ": cannot open file");
        case SmallFile::Problem::NotRegular:
            throw config::ConfigError(path + ": not a regular file (a directory, FIFO or device)");
        case SmallFile::Problem::TooLarge:
            throw config::ConfigError(path + ": too large for a calibration file (" +
                                      std::to_string(file.bytes) + " bytes, at most " +
                                      std::to_string(kMaxYamlBytes) + ")");
        case SmallFile::Problem::None:
            break;
    }
    if (yamlDepth(file.text) > kMaxYamlDepth) {
        throw config::ConfigError(path + ": nested deeper than " + std::to_string(kMaxYamlDepth) +
                                  " levels: not a calibration file");
    }
    cv::FileStorage fs;
    try {
        fs.open(file.text,
                cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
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
