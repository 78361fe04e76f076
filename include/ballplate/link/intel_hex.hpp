#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballplate::link {

/// A malformed Intel HEX file; the message names the file and line.
class HexError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// Contiguous bytes at a flash address.
struct HexSegment {
    std::uint32_t address = 0;
    std::vector<std::uint8_t> bytes;
};

/// A program image as avr-objcopy writes it: data records, merged where they touch.
struct HexImage {
    std::vector<HexSegment> segments;
    /// One past the highest byte address (0 for an empty image).
    std::uint32_t end() const;
    /// The number of data bytes.
    std::size_t size() const;
};

/// Parses Intel HEX text (record types 00 data, 01 end, 02/04 extended addresses, 03/05 start
/// addresses, which carry nothing to flash); `name` goes into errors. Throws HexError on a bad
/// character, length, checksum or record type, or a missing end record.
HexImage parseIntelHex(const std::string& text, const std::string& name);

/// Reads and parses a .hex file; throws HexError (also for a missing or unreadable file).
HexImage loadIntelHex(const std::string& path);

}  // namespace ballplate::link
