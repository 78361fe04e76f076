#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ballplate {

/// A whole file read by readSmallFile, or why it was not.
struct SmallFile {
    enum class Problem { None, Missing, NotRegular, TooLarge, Unreadable };
    Problem problem = Problem::None;
    std::uintmax_t bytes = 0;  ///< its size, when it has one
    std::string text;
};

/// Reads `path` whole if it is a regular file of at most `maxBytes`: never a device, a folder or
/// an endless stream, and nothing larger than the caller expects is held in memory.
inline SmallFile readSmallFile(const std::string& path, std::uintmax_t maxBytes) {
    SmallFile file;
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (error || !std::filesystem::exists(status)) {
        file.problem = SmallFile::Problem::Missing;
        return file;
    }
    if (!std::filesystem::is_regular_file(status)) {
        file.problem = SmallFile::Problem::NotRegular;
        return file;
    }
    file.bytes = std::filesystem::file_size(path, error);
    if (error || file.bytes > maxBytes) {
        file.problem = SmallFile::Problem::TooLarge;
        return file;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        file.problem = SmallFile::Problem::Unreadable;
        return file;
    }
    std::ostringstream text;
    text << in.rdbuf();
    file.text = text.str();
    return file;
}

}  // namespace ballplate
