#include "ballplate/link/intel_hex.hpp"

#include <algorithm>
#include <sstream>

#include "ballplate/common/small_file.hpp"

namespace ballplate::link {
namespace {

int hexDigit(char c) {
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

// The record's bytes after the colon, or an error naming what is wrong.
std::vector<std::uint8_t> recordBytes(const std::string& line, const std::string& where) {
    if (line.size() < 11 || line[0] != ':' || (line.size() - 1) % 2 != 0)
        throw HexError(where + ": not an Intel HEX record");
    std::vector<std::uint8_t> bytes;
    for (std::size_t i = 1; i + 1 < line.size(); i += 2) {
        const int high = hexDigit(line[i]), low = hexDigit(line[i + 1]);
        if (high < 0 || low < 0)
            throw HexError(where + ": a character that is not a hex digit");
        bytes.push_back(static_cast<std::uint8_t>(high * 16 + low));
    }
    if (bytes.size() != bytes[0] + 5u)
        throw HexError(where + ": the record's length says " + std::to_string(bytes[0]) + " bytes");
    std::uint8_t sum = 0;
    for (std::uint8_t b : bytes)
        sum = static_cast<std::uint8_t>(sum + b);
    if (sum != 0)
        throw HexError(where + ": checksum mismatch");
    return bytes;
}

}  // namespace

std::uint32_t HexImage::end() const {
    std::uint32_t last = 0;
    for (const HexSegment& s : segments)
        last = std::max(last, s.address + static_cast<std::uint32_t>(s.bytes.size()));
    return last;
}

std::size_t HexImage::size() const {
    std::size_t n = 0;
    for (const HexSegment& s : segments)
        n += s.bytes.size();
    return n;
}

HexImage parseIntelHex(const std::string& text, const std::string& name) {
    HexImage image;
    std::uint32_t base = 0;
    bool ended = false;
    std::istringstream lines(text);
    std::string line;
    for (int number = 1; std::getline(lines, line); ++number) {
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (line.empty())
            continue;
        const std::string where = name + ":" + std::to_string(number);
        if (ended)
            throw HexError(where + ": a record after the end record");
        const std::vector<std::uint8_t> r = recordBytes(line, where);
        const std::uint32_t offset = (r[1] << 8) | r[2];
        const std::uint8_t type = r[3];
        const std::vector<std::uint8_t> data(r.begin() + 4, r.end() - 1);
        switch (type) {
            case 0x00: {
                const std::uint32_t address = base + offset;
                if (!image.segments.empty() &&
                    image.segments.back().address + image.segments.back().bytes.size() == address) {
                    auto& bytes = image.segments.back().bytes;
                    bytes.insert(bytes.end(), data.begin(), data.end());
                } else {
                    image.segments.push_back({address, data});
                }
                break;
            }
            case 0x01:
                ended = true;
                break;
            case 0x02:
            case 0x04:
                if (data.size() != 2)
                    throw HexError(where + ": an extended address needs 2 bytes");
                base = static_cast<std::uint32_t>((data[0] << 8) | data[1]) << (type == 2 ? 4 : 16);
                break;
            case 0x03:
            case 0x05:
                break;  // where execution starts: the reset vector decides that on an AVR
            default:
                throw HexError(where + ": unknown record type " + std::to_string(type));
        }
    }
    if (!ended)
        throw HexError(name + ": no end record (the file is cut short)");
    return image;
}

HexImage loadIntelHex(const std::string& path) {
    const SmallFile file = readSmallFile(path, 1u << 20);
    switch (file.problem) {
        case SmallFile::Problem::Missing:
            throw HexError(path + ": no such file");
        case SmallFile::Problem::NotRegular:
            throw HexError(path + ": not a regular file (a directory or a device)");
        case SmallFile::Problem::TooLarge:
            throw HexError(path + ": larger than 1 MiB, not a program for an Uno");
        case SmallFile::Problem::Unreadable:
            throw HexError(path + ": cannot open");
        case SmallFile::Problem::None:
            break;
    }
    return parseIntelHex(file.text, path);
}

}  // namespace ballplate::link
