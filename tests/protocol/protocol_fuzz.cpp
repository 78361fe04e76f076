// libFuzzer target for the firmware's line assembler and parsers (built with clang only):
//   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
//         -DBALLPLATE_FUZZ=ON && cmake --build build-fuzz --target protocol_fuzz
//   build-fuzz/tests/protocol_fuzz -max_total_time=60
#include <cstddef>
#include <cstdint>

#include "bp_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    bp_line_buffer buffer;
    bp_line_reset(&buffer);
    for (size_t i = 0; i < size; ++i) {
        if (bp_line_feed(&buffer, data[i]) != BP_FEED_LINE)
            continue;
        bp_command command;
        uint8_t seqKnown = 0;
        if (bp_parse_command(buffer.text, buffer.len, &command, &seqKnown) == BP_OK &&
            command.verb == BP_VERB_SET) {
            for (int32_t v : command.values) {
                if (v < BP_PULSE_FLOOR_US * 100 || v > BP_PULSE_CEIL_US * 100)
                    __builtin_trap();
            }
        }
        bp_reply reply;
        if (bp_parse_reply(buffer.text, buffer.len, &reply) == BP_OK &&
            reply.payloadStart + reply.payloadLen > buffer.len) {
            __builtin_trap();
        }
    }
    return 0;
}
