/* Line framing, CRC and parsing of the ballplate protocol; plain C for the AVR and the host. */
#ifndef BP_PROTOCOL_H
#define BP_PROTOCOL_H

#include <stdint.h>

#include "bp_codes.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF) of `len` bytes. */
uint16_t bp_crc16(const char* data, uint8_t len);

/* Collects bytes into lines; survives any byte sequence. */
typedef struct {
    char text[BP_MAX_LINE + 8]; /* body plus "*XXXX" */
    uint8_t len;
    uint8_t overflow;   /* the line grew past the buffer: reject it at its end */
    uint8_t badByte;    /* a control or non-ASCII byte arrived inside the line */
    uint8_t complete;   /* text holds the last line returned; the next byte starts afresh */
    uint16_t crc;       /* running CRC of the bytes so far, updated as each arrives */
    uint16_t crcAtStar; /* the running CRC just before the most recent '*' */
    uint8_t starPos;    /* where that '*' is (0xFF: none yet) */
} bp_line_buffer;

typedef enum {
    BP_FEED_NONE = 0,      /* keep feeding */
    BP_FEED_LINE = 1,      /* text[0..len) holds a complete line (without the newline) */
    BP_FEED_TOO_LONG = 2,  /* a line ended that did not fit: answer BP_ERR_TOO_LONG */
    BP_FEED_MALFORMED = 3, /* a line ended that held a control or non-ASCII byte */
    BP_FEED_STOP = 4       /* the stop byte arrived: act now; the partial line is dropped */
} bp_feed_result;

/* Starts empty. */
void bp_line_reset(bp_line_buffer* buffer);
/* Feeds one received byte. */
bp_feed_result bp_line_feed(bp_line_buffer* buffer, uint8_t byte);

/* One parsed command. */
typedef struct {
    uint16_t seq;
    uint8_t verb; /* enum bp_verb */
    uint8_t argc;
    int32_t values[3]; /* SET: pulses in hundredths of a µs; PUT: the value */
    char key[8];       /* GET and PUT: the setting's name */
} bp_command;

/* Parses a complete line (body "*XXXX"). Returns BP_OK or an enum bp_error; on errors after
 * the sequence number, `out->seq` is valid and `*seqKnown` is set so the reply can carry it. */
uint8_t bp_parse_command(const char* line, uint8_t len, bp_command* out, uint8_t* seqKnown);

/* bp_parse_command for a line from the buffer, using the CRC computed as its bytes arrived, so
 * the newline costs no CRC pass (the firmware's command-to-output path). Same results. */
uint8_t bp_parse_buffered(const bp_line_buffer* buffer, bp_command* out, uint8_t* seqKnown);

/* One step of bp_crc16: `crc` updated with `byte`. */
uint16_t bp_crc16_update(uint16_t crc, uint8_t byte);

/* True when `seq` is ahead of `last` by 1..32767 (modulo 65536). */
uint8_t bp_seq_is_newer(uint16_t last, uint16_t seq);

/* Appends "*XXXX\n" to the `len` bytes in `line` (which must have room); returns the new length. */
uint8_t bp_seal_line(char* line, uint8_t len);

/* A reply or push as the host reads it. */
typedef enum { BP_REPLY_OK = 1, BP_REPLY_ERROR = 2, BP_REPLY_PUSH = 3 } bp_reply_kind;
typedef struct {
    uint8_t kind;   /* bp_reply_kind */
    uint8_t code;   /* error code for BP_REPLY_ERROR */
    uint8_t hasSeq; /* an error for an unreadable line carries no sequence */
    uint16_t seq;
    uint8_t payloadStart; /* offset of the text after "ok <seq> " / the push's '!' (0 if none) */
    uint8_t payloadLen;
} bp_reply;

/* Parses one reply line (without the newline). Returns BP_OK, BP_ERR_CRC or BP_ERR_MALFORMED. */
uint8_t bp_parse_reply(const char* line, uint8_t len, bp_reply* out);

#ifdef __cplusplus
}
#endif

#endif
