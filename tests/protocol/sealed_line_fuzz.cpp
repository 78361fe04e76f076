// libFuzzer target past the CRC: each input is a line body, sealed with its correct CRC before
// it goes through the firmware's line assembler and both parsers, so the fuzzer spends its
// time in the grammar rather than on checksums. Build and run: tools/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "bp_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    char line[BP_MAX_LINE + 8];
    const uint8_t n = static_cast<uint8_t>(size < BP_MAX_LINE ? size : BP_MAX_LINE);
    std::memcpy(line, data, n);
    const uint8_t sealed = bp_seal_line(line, n);
    bp_line_buffer buffer;
    bp_line_reset(&buffer);
    for (uint8_t i = 0; i < sealed; ++i) {
        const bp_feed_result fed = bp_line_feed(&buffer, static_cast<uint8_t>(line[i]));
        if (fed != BP_FEED_LINE)
            continue;
        bp_command direct{}, buffered{};
        uint8_t seqDirect = 0, seqBuffered = 0;
        const uint8_t a = bp_parse_command(buffer.text, buffer.len, &direct, &seqDirect);
        const uint8_t b = bp_parse_buffered(&buffer, &buffered, &seqBuffered);
        // The firmware's path (CRC summed as bytes arrive) must agree with the plain parser.
        if (a != b || seqDirect != seqBuffered || (a == BP_OK && direct.verb != buffered.verb))
            __builtin_trap();
        if (a == BP_OK && direct.verb == BP_VERB_SET) {
            for (int32_t v : direct.values) {
                if (v < BP_PULSE_FLOOR_US * 100 || v > BP_PULSE_CEIL_US * 100)
                    __builtin_trap();  // nothing out of range may reach a servo
            }
        }
        if (a == BP_OK && (direct.verb == BP_VERB_GET || direct.verb == BP_VERB_PUT) &&
            std::memchr(direct.key, '\0', sizeof direct.key) == nullptr)
            __builtin_trap();
        bp_reply reply;
        if (bp_parse_reply(buffer.text, buffer.len, &reply) == BP_OK &&
            reply.payloadStart + reply.payloadLen > buffer.len)
            __builtin_trap();
    }
    return 0;
}
