#include "bp_protocol.h"

#include <string.h>

/* CRC-16/CCITT of each 4-bit value: two look-ups a byte instead of eight shifts, which keeps
 * the firmware's command-to-output latency under a millisecond; 32 bytes of table. */
static const uint16_t kNibbleCrc[16] = {0x0000, 0x1021, 0x2042, 0x3063, 0x4084, 0x50A5,
                                        0x60C6, 0x70E7, 0x8108, 0x9129, 0xA14A, 0xB16B,
                                        0xC18C, 0xD1AD, 0xE1CE, 0xF1EF};

uint16_t bp_crc16_update(uint16_t crc, uint8_t byte) {
    crc = (uint16_t)((crc << 4) ^ kNibbleCrc[(uint8_t)((crc >> 12) ^ (byte >> 4))]);
    return (uint16_t)((crc << 4) ^ kNibbleCrc[(uint8_t)((crc >> 12) ^ (byte & 0x0F))]);
}

uint16_t bp_crc16(const char* data, uint8_t len) {
    uint16_t crc = 0xFFFF;
    for (uint8_t i = 0; i < len; ++i)
        crc = bp_crc16_update(crc, (uint8_t)data[i]);
    return crc;
}

void bp_line_reset(bp_line_buffer* b) {
    b->len = 0;
    b->overflow = 0;
    b->badByte = 0;
    b->complete = 0;
    b->crc = 0xFFFF;
    b->crcAtStar = 0xFFFF;
    b->starPos = 0xFF;
    b->text[0] = '\0';
}

bp_feed_result bp_line_feed(bp_line_buffer* b, uint8_t byte) {
    if (b->complete)
        bp_line_reset(b);
    if (byte == BP_STOP_BYTE) {
        bp_line_reset(b);
        return BP_FEED_STOP;
    }
    if (byte == '\n') {
        const uint8_t overflow = b->overflow;
        const uint8_t bad = b->badByte;
        const uint8_t empty = b->len == 0;
        if (overflow || bad || empty)
            bp_line_reset(b);
        if (overflow)
            return BP_FEED_TOO_LONG;
        if (bad)
            return BP_FEED_MALFORMED;
        if (empty)
            return BP_FEED_NONE;
        b->text[b->len] = '\0';
        b->complete = 1;
        return BP_FEED_LINE;
    }
    if (byte == '\r')
        return BP_FEED_NONE;
    if (byte < 0x20 || byte >= 0x7F) {
        b->badByte = 1;
        return BP_FEED_NONE;
    }
    if (b->len >= sizeof(b->text) - 1) {
        b->overflow = 1;
        return BP_FEED_NONE;
    }
    if (byte == '*') {
        b->crcAtStar = b->crc;
        b->starPos = b->len;
    }
    b->crc = bp_crc16_update(b->crc, byte);
    b->text[b->len++] = (char)byte;
    return BP_FEED_NONE;
}

static int8_t hexValue(char c) {
    if (c >= '0' && c <= '9')
        return (int8_t)(c - '0');
    /* Upper case only: a flipped case bit must not pass as the same CRC. */
    if (c >= 'A' && c <= 'F')
        return (int8_t)(c - 'A' + 10);
    return -1;
}

/* Checks "body*XXXX" against `bodyCrc` (the CRC of the body, or computed here if null). */
static uint8_t checkCrcWith(const char* line, uint8_t len, const uint16_t* bodyCrc,
                            uint8_t* bodyLen) {
    if (len < 6 || line[len - 5] != '*')
        return BP_ERR_MALFORMED;
    uint16_t given = 0;
    for (uint8_t i = len - 4; i < len; ++i) {
        const int8_t v = hexValue(line[i]);
        if (v < 0)
            return BP_ERR_MALFORMED;
        given = (uint16_t)((given << 4) | (uint16_t)v);
    }
    *bodyLen = (uint8_t)(len - 5);
    const uint16_t actual = bodyCrc ? *bodyCrc : bp_crc16(line, *bodyLen);
    if (actual != given)
        return BP_ERR_CRC;
    return BP_OK;
}

static uint8_t checkCrc(const char* line, uint8_t len, uint8_t* bodyLen) {
    return checkCrcWith(line, len, 0, bodyLen);
}

/* Reads an unsigned decimal of 1..maxDigits digits at line[*pos]. */
static uint8_t readUnsigned(const char* s, uint8_t end, uint8_t* pos, uint8_t maxDigits,
                            uint32_t* value) {
    uint8_t digits = 0;
    uint32_t v = 0;
    while (*pos < end && s[*pos] >= '0' && s[*pos] <= '9') {
        if (++digits > maxDigits)
            return 0;
        v = v * 10u + (uint32_t)(s[*pos] - '0');
        ++*pos;
    }
    *value = v;
    return digits > 0;
}

/* Reads one space, which must be followed by something. */
static uint8_t readSpace(const char* s, uint8_t end, uint8_t* pos) {
    if (*pos + 1 >= end || s[*pos] != ' ')
        return 0;
    ++*pos;
    return 1;
}

/* A pulse "1500", "1500.2" or "1500.25" in hundredths of a µs. */
static uint8_t readPulse(const char* s, uint8_t end, uint8_t* pos, int32_t* centi) {
    uint32_t whole = 0;
    if (!readUnsigned(s, end, pos, 4, &whole))
        return BP_ERR_BAD_ARGUMENT;
    uint32_t fraction = 0;
    if (*pos < end && s[*pos] == '.') {
        ++*pos;
        const uint8_t start = *pos;
        if (!readUnsigned(s, end, pos, 2, &fraction))
            return BP_ERR_BAD_ARGUMENT;
        if (*pos - start == 1)
            fraction *= 10u;
    }
    if (*pos < end && s[*pos] != ' ')
        return BP_ERR_BAD_ARGUMENT; /* "15x0" is no number */
    if (whole < BP_PULSE_FLOOR_US || whole > BP_PULSE_CEIL_US ||
        (whole == BP_PULSE_CEIL_US && fraction > 0)) {
        return BP_ERR_OUT_OF_RANGE;
    }
    *centi = (int32_t)(whole * 100u + fraction);
    return BP_OK;
}

static uint8_t readInteger(const char* s, uint8_t end, uint8_t* pos, int32_t* value) {
    uint8_t negative = 0;
    if (*pos < end && s[*pos] == '-') {
        negative = 1;
        ++*pos;
    }
    uint32_t magnitude = 0;
    if (!readUnsigned(s, end, pos, 9, &magnitude))
        return BP_ERR_BAD_ARGUMENT;
    *value = negative ? -(int32_t)magnitude : (int32_t)magnitude;
    return BP_OK;
}

static uint8_t readKey(const char* s, uint8_t end, uint8_t* pos, char* key) {
    uint8_t n = 0;
    while (*pos < end &&
           ((s[*pos] >= 'a' && s[*pos] <= 'z') || (s[*pos] >= '0' && s[*pos] <= '9'))) {
        if (n >= 7)
            return BP_ERR_BAD_ARGUMENT;
        key[n++] = s[(*pos)++];
    }
    key[n] = '\0';
    return n > 0 ? BP_OK : BP_ERR_BAD_ARGUMENT;
}

static const struct {
    const char* name;
    uint8_t verb;
} kVerbs[] = {{"PING", BP_VERB_PING},     {"SET", BP_VERB_SET},     {"LEVEL", BP_VERB_LEVEL},
              {"STATUS", BP_VERB_STATUS}, {"CLEAR", BP_VERB_CLEAR}, {"GET", BP_VERB_GET},
              {"PUT", BP_VERB_PUT},       {"SAVE", BP_VERB_SAVE},   {"DEFAULTS", BP_VERB_DEFAULTS},
              {"HELLO", BP_VERB_HELLO}};

static uint8_t readVerb(const char* s, uint8_t end, uint8_t* pos, uint8_t* verb) {
    const uint8_t start = *pos;
    while (*pos < end && s[*pos] >= 'A' && s[*pos] <= 'Z')
        ++*pos;
    const uint8_t n = (uint8_t)(*pos - start);
    if (n == 0)
        return BP_ERR_MALFORMED;
    for (uint8_t i = 0; i < sizeof(kVerbs) / sizeof(kVerbs[0]); ++i) {
        if (strlen(kVerbs[i].name) == n && memcmp(kVerbs[i].name, s + start, n) == 0) {
            *verb = kVerbs[i].verb;
            return BP_OK;
        }
    }
    return BP_ERR_UNKNOWN_VERB;
}

static uint8_t parseArguments(const char* s, uint8_t end, uint8_t* pos, bp_command* out) {
    uint8_t status = BP_OK;
    switch (out->verb) {
        case BP_VERB_SET:
            for (uint8_t i = 0; i < 3; ++i) {
                if (!readSpace(s, end, pos))
                    return BP_ERR_BAD_ARGUMENT;
                status = readPulse(s, end, pos, &out->values[i]);
                if (status != BP_OK)
                    return status;
            }
            out->argc = 3;
            break;
        case BP_VERB_GET:
            if (!readSpace(s, end, pos))
                return BP_ERR_BAD_ARGUMENT;
            status = readKey(s, end, pos, out->key);
            out->argc = 1;
            break;
        case BP_VERB_PUT:
            if (!readSpace(s, end, pos))
                return BP_ERR_BAD_ARGUMENT;
            status = readKey(s, end, pos, out->key);
            if (status != BP_OK)
                return status;
            if (!readSpace(s, end, pos))
                return BP_ERR_BAD_ARGUMENT;
            status = readInteger(s, end, pos, &out->values[0]);
            out->argc = 2;
            break;
        default:
            break;
    }
    if (status != BP_OK)
        return status;
    return *pos == end ? BP_OK : BP_ERR_BAD_ARGUMENT;
}

static uint8_t parseCommand(const char* line, uint8_t len, const uint16_t* bodyCrc, bp_command* out,
                            uint8_t* seqKnown) {
    memset(out, 0, sizeof(*out));
    *seqKnown = 0;
    uint8_t end = 0;
    const uint8_t crc = checkCrcWith(line, len, bodyCrc, &end);
    if (crc != BP_OK)
        return crc;
    if (end > BP_MAX_LINE)
        return BP_ERR_TOO_LONG;
    uint8_t pos = 0;
    uint32_t seq = 0;
    if (!readUnsigned(line, end, &pos, 5, &seq) || seq > 65535u)
        return BP_ERR_MALFORMED;
    out->seq = (uint16_t)seq;
    *seqKnown = 1;
    if (!readSpace(line, end, &pos))
        return BP_ERR_MALFORMED;
    const uint8_t verb = readVerb(line, end, &pos, &out->verb);
    if (verb != BP_OK)
        return verb;
    return parseArguments(line, end, &pos, out);
}

uint8_t bp_parse_command(const char* line, uint8_t len, bp_command* out, uint8_t* seqKnown) {
    return parseCommand(line, len, 0, out, seqKnown);
}

uint8_t bp_parse_buffered(const bp_line_buffer* b, bp_command* out, uint8_t* seqKnown) {
    /* The running CRC at the last '*' is the body's CRC when that '*' is the one before the
     * four hex digits; otherwise fall back to computing it. */
    const uint8_t useRunning = b->len >= 5 && b->starPos == (uint8_t)(b->len - 5);
    return parseCommand(b->text, b->len, useRunning ? &b->crcAtStar : 0, out, seqKnown);
}

uint8_t bp_seq_is_newer(uint16_t last, uint16_t seq) {
    const uint16_t ahead = (uint16_t)(seq - last);
    return ahead >= 1u && ahead <= 32767u;
}

uint8_t bp_seal_line(char* line, uint8_t len) {
    static const char kHex[] = "0123456789ABCDEF";
    const uint16_t crc = bp_crc16(line, len);
    line[len++] = '*';
    for (int8_t shift = 12; shift >= 0; shift -= 4)
        line[len++] = kHex[(crc >> shift) & 0xF];
    line[len++] = '\n';
    return len;
}

uint8_t bp_parse_reply(const char* line, uint8_t len, bp_reply* out) {
    memset(out, 0, sizeof(*out));
    uint8_t end = 0;
    const uint8_t crc = checkCrc(line, len, &end);
    if (crc != BP_OK)
        return crc;
    uint8_t pos = 0;
    uint32_t number = 0;
    if (end >= 1 && line[0] == '!') {
        out->kind = BP_REPLY_PUSH;
        out->payloadStart = 1;
        out->payloadLen = (uint8_t)(end - 1);
        return end > 1 ? BP_OK : BP_ERR_MALFORMED;
    }
    if (end >= 4 && memcmp(line, "ok ", 3) == 0) {
        out->kind = BP_REPLY_OK;
        pos = 3;
    } else if (end >= 8 && memcmp(line, "error:", 6) == 0) {
        out->kind = BP_REPLY_ERROR;
        pos = 6;
        if (!readUnsigned(line, end, &pos, 3, &number) || number == 0 || number > 255) {
            return BP_ERR_MALFORMED;
        }
        out->code = (uint8_t)number;
        if (!readSpace(line, end, &pos))
            return BP_ERR_MALFORMED;
        if (line[pos] == '-' && pos + 1 == end)
            return BP_OK; /* no sequence to echo */
    } else {
        return BP_ERR_MALFORMED;
    }
    if (!readUnsigned(line, end, &pos, 5, &number) || number > 65535u)
        return BP_ERR_MALFORMED;
    out->seq = (uint16_t)number;
    out->hasSeq = 1;
    if (pos == end)
        return BP_OK;
    if (out->kind != BP_REPLY_OK || !readSpace(line, end, &pos))
        return BP_ERR_MALFORMED;
    out->payloadStart = pos;
    out->payloadLen = (uint8_t)(end - pos);
    return BP_OK;
}
