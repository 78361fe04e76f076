#include <gtest/gtest.h>

#include <random>
#include <string>

#include "bp_protocol.h"

namespace {

// A command line as the host sends it: body, "*CRC", without the newline.
std::string sealed(const std::string& body) {
    char line[BP_MAX_REPLY + 8];
    body.copy(line, body.size());
    const uint8_t n = bp_seal_line(line, static_cast<uint8_t>(body.size()));
    return std::string(line, n - 1);
}

uint8_t parse(const std::string& line, bp_command& out, uint8_t& seqKnown) {
    return bp_parse_command(line.data(), static_cast<uint8_t>(line.size()), &out, &seqKnown);
}

uint8_t parse(const std::string& line) {
    bp_command out;
    uint8_t seqKnown = 0;
    return parse(line, out, seqKnown);
}

TEST(Crc16, MatchesTheCcittFalseCheckValue) {
    // The standard check value of CRC-16/CCITT-FALSE over "123456789".
    EXPECT_EQ(bp_crc16("123456789", 9), 0x29B1);
}

TEST(Parse, SetCarriesThreePulsesInHundredthsOfAMicrosecond) {
    bp_command c;
    uint8_t seqKnown = 0;
    ASSERT_EQ(parse(sealed("42 SET 1500 1087.5 976.25"), c, seqKnown), BP_OK);
    EXPECT_EQ(c.seq, 42);
    EXPECT_EQ(c.verb, BP_VERB_SET);
    EXPECT_EQ(c.values[0], 150000);
    EXPECT_EQ(c.values[1], 108750);
    EXPECT_EQ(c.values[2], 97625);
}

TEST(Parse, EveryVerbIsKnown) {
    for (const char* body : {"1 PING", "2 LEVEL", "3 STATUS", "4 CLEAR", "5 SAVE", "6 DEFAULTS",
                             "7 GET wdt", "8 PUT wdt 300", "9 PUT trim2 -15", "10 HELLO"}) {
        EXPECT_EQ(parse(sealed(body)), BP_OK) << body;
    }
    bp_command c;
    uint8_t seqKnown = 0;
    ASSERT_EQ(parse(sealed("9 PUT trim2 -15"), c, seqKnown), BP_OK);
    EXPECT_STREQ(c.key, "trim2");
    EXPECT_EQ(c.values[0], -15);
}

TEST(Parse, CorruptedLinesFailTheCrc) {
    std::string line = sealed("42 SET 1500 1500 1500");
    line[7] = '6';  // one digit changed in transit
    EXPECT_EQ(parse(line), BP_ERR_CRC);
    EXPECT_EQ(parse("42 SET 1500 1500 1500"), BP_ERR_MALFORMED);  // no CRC at all
    EXPECT_EQ(parse("42 PING*ZZZZ"), BP_ERR_MALFORMED);
}

TEST(Parse, MalformedCommandsAreNamedByTheirFault) {
    EXPECT_EQ(parse(sealed("SET 1500 1500 1500")), BP_ERR_MALFORMED);  // no sequence
    EXPECT_EQ(parse(sealed("70000 PING")), BP_ERR_MALFORMED);          // sequence too big
    EXPECT_EQ(parse(sealed("1  PING")), BP_ERR_MALFORMED);             // double space
    EXPECT_EQ(parse(sealed("1 JUMP")), BP_ERR_UNKNOWN_VERB);
    EXPECT_EQ(parse(sealed("1 SET 1500 1500")), BP_ERR_BAD_ARGUMENT);  // two pulses
    EXPECT_EQ(parse(sealed("1 SET 1500 1500 1500 1500")), BP_ERR_BAD_ARGUMENT);
    EXPECT_EQ(parse(sealed("1 SET 1500 15x0 1500")), BP_ERR_BAD_ARGUMENT);
    EXPECT_EQ(parse(sealed("1 SET 1500 1500.123 1500")), BP_ERR_BAD_ARGUMENT);
    EXPECT_EQ(parse(sealed("1 SET 1500 9000 1500")), BP_ERR_OUT_OF_RANGE);
    EXPECT_EQ(parse(sealed("1 SET 1500 300 1500")), BP_ERR_OUT_OF_RANGE);
    EXPECT_EQ(parse(sealed("1 PING extra")), BP_ERR_BAD_ARGUMENT);
    EXPECT_EQ(parse(sealed("1 PUT WDT 3")), BP_ERR_BAD_ARGUMENT);  // keys are lower case
    EXPECT_EQ(parse(sealed("1 PUT wdt")), BP_ERR_BAD_ARGUMENT);
}

TEST(Parse, ErrorsAfterTheSequenceNumberStillReportIt) {
    bp_command c;
    uint8_t seqKnown = 0;
    EXPECT_EQ(parse(sealed("77 JUMP"), c, seqKnown), BP_ERR_UNKNOWN_VERB);
    EXPECT_TRUE(seqKnown);
    EXPECT_EQ(c.seq, 77);
    EXPECT_EQ(parse(std::string("77 JUMP*0000"), c, seqKnown), BP_ERR_CRC);
    EXPECT_FALSE(seqKnown);  // a corrupted line's number cannot be trusted
}

TEST(Sequence, OnlyNumbersAheadOfTheLastAreNewer) {
    EXPECT_TRUE(bp_seq_is_newer(10, 11));
    EXPECT_TRUE(bp_seq_is_newer(10, 15));    // lost lines in between are fine
    EXPECT_FALSE(bp_seq_is_newer(10, 10));   // a repeat
    EXPECT_FALSE(bp_seq_is_newer(10, 9));    // a stale line
    EXPECT_TRUE(bp_seq_is_newer(65535, 0));  // wrap-around
    EXPECT_FALSE(bp_seq_is_newer(0, 40000));
}

TEST(LineBuffer, AssemblesLinesAndIgnoresCarriageReturns) {
    bp_line_buffer b;
    bp_line_reset(&b);
    const std::string input = "1 PING*ABCD\r\n";
    bp_feed_result last = BP_FEED_NONE;
    for (char ch : input)
        last = bp_line_feed(&b, static_cast<uint8_t>(ch));
    EXPECT_EQ(last, BP_FEED_LINE);
    EXPECT_EQ(std::string(b.text, b.len), "1 PING*ABCD");
}

// A returned line leaves the buffer: the next line is not appended to it.
TEST(LineBuffer, ConsecutiveLinesAreSeparate) {
    bp_line_buffer b;
    bp_line_reset(&b);
    for (char ch : std::string("1 PING\n"))
        bp_line_feed(&b, static_cast<uint8_t>(ch));
    bp_feed_result last = BP_FEED_NONE;
    for (char ch : std::string("2 LEVEL\n"))
        last = bp_line_feed(&b, static_cast<uint8_t>(ch));
    EXPECT_EQ(last, BP_FEED_LINE);
    EXPECT_EQ(std::string(b.text, b.len), "2 LEVEL");
}

TEST(LineBuffer, OversizedLinesAreRejectedWhole) {
    bp_line_buffer b;
    bp_line_reset(&b);
    for (int i = 0; i < 200; ++i)
        EXPECT_EQ(bp_line_feed(&b, 'A'), BP_FEED_NONE);
    EXPECT_EQ(bp_line_feed(&b, '\n'), BP_FEED_TOO_LONG);
    for (char ch : std::string("5 PING"))
        bp_line_feed(&b, static_cast<uint8_t>(ch));
    EXPECT_EQ(bp_line_feed(&b, '\n'), BP_FEED_LINE);  // the next line is unaffected
    EXPECT_EQ(std::string(b.text, b.len), "5 PING");
}

TEST(LineBuffer, ControlBytesSpoilOnlyTheirLine) {
    bp_line_buffer b;
    bp_line_reset(&b);
    for (uint8_t ch : {uint8_t('1'), uint8_t(0x00), uint8_t(0xFF), uint8_t(' ')})
        bp_line_feed(&b, ch);
    EXPECT_EQ(bp_line_feed(&b, '\n'), BP_FEED_MALFORMED);
}

TEST(LineBuffer, StopByteActsAtOnceAndDropsThePartialLine) {
    bp_line_buffer b;
    bp_line_reset(&b);
    for (char ch : std::string("3 SET 15"))
        bp_line_feed(&b, static_cast<uint8_t>(ch));
    EXPECT_EQ(bp_line_feed(&b, BP_STOP_BYTE), BP_FEED_STOP);
    EXPECT_EQ(b.len, 0);
}

TEST(Reply, OkErrorAndPushAreRecognised) {
    bp_reply r;
    std::string line = sealed("ok 12 state=run");
    ASSERT_EQ(bp_parse_reply(line.data(), line.size(), &r), BP_OK);
    EXPECT_EQ(r.kind, BP_REPLY_OK);
    EXPECT_EQ(r.seq, 12);
    EXPECT_EQ(line.substr(r.payloadStart, r.payloadLen), "state=run");
    line = sealed("error:4 13");
    ASSERT_EQ(bp_parse_reply(line.data(), line.size(), &r), BP_OK);
    EXPECT_EQ(r.kind, BP_REPLY_ERROR);
    EXPECT_EQ(r.code, BP_ERR_OUT_OF_ORDER);
    EXPECT_TRUE(r.hasSeq);
    line = sealed("error:1 -");
    ASSERT_EQ(bp_parse_reply(line.data(), line.size(), &r), BP_OK);
    EXPECT_FALSE(r.hasSeq);
    line = sealed("!boot fw=1.0.0 proto=1");
    ASSERT_EQ(bp_parse_reply(line.data(), line.size(), &r), BP_OK);
    EXPECT_EQ(r.kind, BP_REPLY_PUSH);
    EXPECT_EQ(line.substr(r.payloadStart, r.payloadLen), "boot fw=1.0.0 proto=1");
    line = sealed("okay 12");
    EXPECT_EQ(bp_parse_reply(line.data(), line.size(), &r), BP_ERR_MALFORMED);
}

// Counts lines that parse as commands when `bytes` are fed in.
int acceptedCommands(const std::string& bytes, int* lines) {
    bp_line_buffer b;
    bp_line_reset(&b);
    int accepted = 0;
    for (char ch : bytes) {
        if (bp_line_feed(&b, static_cast<uint8_t>(ch)) != BP_FEED_LINE)
            continue;
        ++*lines;
        bp_command c;
        uint8_t seqKnown = 0;
        if (bp_parse_command(b.text, b.len, &c, &seqKnown) == BP_OK)
            ++accepted;
    }
    return accepted;
}

// The firmware's path (CRC computed as bytes arrive) must agree with parsing the whole line.
TEST(Parse, BufferedParsingAgreesWithWholeLineParsing) {
    std::mt19937 random(9);
    std::uniform_int_distribution<int> printable(0x20, 0x7E);
    const std::string valid = sealed("77 SET 1500.25 1087.5 976");
    std::vector<std::string> lines = {valid, sealed("5 PING"), "1*2*3*4567", "*ABCD", "12 PING*"};
    for (int i = 0; i < 3000; ++i) {
        std::string line = valid;
        line[random() % line.size()] = static_cast<char>(printable(random));
        lines.push_back(line);
    }
    for (const auto& line : lines) {
        bp_line_buffer b;
        bp_line_reset(&b);
        bp_feed_result result = BP_FEED_NONE;
        for (char ch : line + "\n")
            result = bp_line_feed(&b, static_cast<uint8_t>(ch));
        ASSERT_EQ(result, BP_FEED_LINE) << line;
        bp_command whole, buffered;
        uint8_t seqWhole = 0, seqBuffered = 0;
        const uint8_t a = parse(line, whole, seqWhole);
        const uint8_t c = bp_parse_buffered(&b, &buffered, &seqBuffered);
        ASSERT_EQ(a, c) << line;
        ASSERT_EQ(seqWhole, seqBuffered) << line;
        if (a == BP_OK) {
            ASSERT_EQ(whole.values[0], buffered.values[0]) << line;
        }
    }
}

// Noise must never parse as a command: the CRC stands between line noise and the servos.
TEST(Parse, RandomBytesAndRandomTextNeverMakeACommand) {
    std::mt19937 random(11);
    std::uniform_int_distribution<int> anyByte(0, 255);
    std::uniform_int_distribution<int> printable(0x20, 0x7E);
    std::uniform_int_distribution<int> length(1, 70);
    std::string noise, text;
    for (int i = 0; i < 20000; ++i) {
        for (int k = length(random); k > 0; --k) {
            noise += static_cast<char>(anyByte(random));
            text += static_cast<char>(printable(random));
        }
        noise += '\n';
        text += '\n';
    }
    int lines = 0;
    EXPECT_EQ(acceptedCommands(noise, &lines), 0);
    lines = 0;
    EXPECT_EQ(acceptedCommands(text, &lines), 0);
    EXPECT_GT(lines, 19000);  // the printable lines all reached the parser
}

// CRC-16/CCITT catches every error of up to three bits in lines this short.
TEST(Parse, AnyOneToThreeBitErrorsInAValidLineAreCaught) {
    std::mt19937 random(5);
    const std::string valid = sealed("1234 SET 1500.25 1087.5 976") + "\n";
    std::uniform_int_distribution<int> flips(1, 3);
    std::uniform_int_distribution<int> position(0, static_cast<int>(valid.size()) - 2);
    std::uniform_int_distribution<int> bit(0, 7);
    std::string corrupted;
    for (int i = 0; i < 10000; ++i) {
        std::string line = valid;
        for (int f = flips(random); f > 0; --f)
            line[position(random)] ^= static_cast<char>(1 << bit(random));
        if (line == valid)
            continue;  // two flips undid each other
        corrupted += line;
        corrupted += '\n';  // in case a flip hit a byte that ended the line early
    }
    int lines = 0;
    EXPECT_EQ(acceptedCommands(corrupted, &lines), 0);
    lines = 0;
    EXPECT_EQ(acceptedCommands(valid, &lines), 1);  // and the intact line does parse
}

}  // namespace
