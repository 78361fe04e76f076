#include "ballplate/link/firmware_link.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "bp_protocol.h"

namespace ballplate::link {
namespace {

constexpr unsigned kBaud = 115200;

std::string sealed(const std::string& body) {
    // The firmware answers a longer body with error:3; refusing it here names the command.
    if (body.size() > BP_MAX_LINE) {
        throw LinkError("command too long for the firmware (" + std::to_string(body.size()) +
                        " bytes, at most " + std::to_string(BP_MAX_LINE) +
                        "): " + body.substr(0, 24) + "…");
    }
    char line[BP_MAX_LINE + 8];
    const auto n = static_cast<std::uint8_t>(body.copy(line, BP_MAX_LINE));
    return std::string(line, bp_seal_line(line, n));
}

// "SET 1500 1087.5 976.25": the shortest exact form of each pulse (hundredths of a µs), since
// every byte on the wire adds to the command's latency.
std::string setCommand(const std::array<double, 3>& pulsesUs) {
    std::string text = "SET";
    for (double pulse : pulsesUs) {
        // The protocol's range, checked here for every sender (loop, commissioning, the CLI):
        // "%.2f" would print NaN as "nan" and a huge value as a number the firmware misreads.
        if (!std::isfinite(pulse) || pulse < 400.0 || pulse > 2600.0) {
            char shown[32];
            std::snprintf(shown, sizeof shown, "%.6g", pulse);
            throw LinkError(std::string("refusing to send pulse ") + shown +
                            " us: outside the firmware's 400-2600 us");
        }
        char number[24];
        std::snprintf(number, sizeof number, "%.2f", pulse);
        std::string value = number;
        while (value.back() == '0')
            value.pop_back();
        if (value.back() == '.')
            value.pop_back();
        text += " " + value;
    }
    return text;
}

// "boot fw=1.0.0 proto=1 reset=01" → the value of `key`, or "".
std::string field(const std::string& text, const std::string& key) {
    std::istringstream words(text);
    for (std::string word; words >> word;) {
        if (word.rfind(key + "=", 0) == 0)
            return word.substr(key.size() + 1);
    }
    return {};
}

}  // namespace

FirmwareLink::FirmwareLink(const std::string& port, std::chrono::milliseconds bootWait)
    : port_(std::make_unique<SerialPort>(port, kBaud)) {
    using Clock = std::chrono::steady_clock;
    // Opening an Uno resets it (banner after its boot), but a board already running sends
    // none: say HELLO every 250 ms meanwhile (it starts our session's numbering whatever the
    // firmware saw before), and stop at the first reply, which follows any boot pushes.
    constexpr auto kPingEvery = std::chrono::milliseconds(250);
    const auto deadline = Clock::now() + bootWait;
    const std::uint16_t firstPing = nextSeq_;
    auto nextPing = Clock::now();
    bool answered = false;
    while (!answered && Clock::now() < deadline) {
        if (Clock::now() >= nextPing) {
            port_->write(sealed(std::to_string(nextSeq_++) + " HELLO"));
            nextPing = Clock::now() + kPingEvery;
        }
        const auto until = std::min(nextPing, deadline);
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
        const auto line = port_->readLine(std::max(left, std::chrono::milliseconds(1)));
        if (!line)
            continue;
        bp_reply parsed;
        if (line->size() <= 255 &&
            bp_parse_reply(line->data(), static_cast<std::uint8_t>(line->size()), &parsed) ==
                BP_OK &&
            parsed.kind == BP_REPLY_OK && parsed.hasSeq &&
            static_cast<std::uint16_t>(parsed.seq - firstPing) <
                static_cast<std::uint16_t>(nextSeq_ - firstPing)) {
            answered = true;
            const std::string payload = line->substr(parsed.payloadStart, parsed.payloadLen);
            if (banner_.protocolVersion == 0) {
                banner_.firmwareVersion = field(payload, "fw");
                banner_.protocolVersion = std::atoi(field(payload, "proto").c_str());
            }
        } else {
            handleLine(*line, std::nullopt, nullptr);
        }
    }
    if (!answered)
        throw LinkError(port + ": no reply from the firmware");
    if (banner_.protocolVersion != BP_PROTOCOL_VERSION) {
        throw LinkError(port + ": firmware speaks protocol " +
                        std::to_string(banner_.protocolVersion) + ", this host speaks " +
                        std::to_string(BP_PROTOCOL_VERSION));
    }
    health_ = LinkHealth{};
}

void FirmwareLink::handlePush(const std::string& text) {
    if (text.rfind("boot", 0) == 0) {
        if (banner_.protocolVersion != 0)
            ++health_.resets;
        banner_.firmwareVersion = field(text, "fw");
        banner_.protocolVersion = std::atoi(field(text, "proto").c_str());
        banner_.resetCause = field(text, "reset");
        lastAlarm_ = 0;
    } else if (text.rfind("settings:defaults", 0) == 0) {
        settingsRestoredReason_ = field(text, "reason");
    } else if (text.rfind("alarm:", 0) == 0) {
        lastAlarm_ = std::atoi(text.c_str() + 6);
        ++health_.alarms;
    }
}

bool FirmwareLink::handleLine(const std::string& line, std::optional<std::uint16_t> awaited,
                              Reply* reply) {
    bp_reply parsed;
    if (line.size() > 255 ||
        bp_parse_reply(line.data(), static_cast<std::uint8_t>(line.size()), &parsed) != BP_OK) {
        ++health_.badLines;
        // A reply cut short by a reset runs into the boot banner on one line (a firmware before
        // 1.0.1 sends no newline first): the push after the last '!' may still be whole.
        const auto push = line.rfind('!');
        if (push != std::string::npos && push > 0)
            return handleLine(line.substr(push), awaited, reply);
        return false;
    }
    const std::string payload = line.substr(parsed.payloadStart, parsed.payloadLen);
    if (parsed.kind == BP_REPLY_PUSH) {
        handlePush(payload);
        return false;
    }
    if (!awaited || !parsed.hasSeq || parsed.seq != *awaited)
        return false;  // stale reply
    reply->answered = true;
    reply->ok = parsed.kind == BP_REPLY_OK;
    reply->errorCode = parsed.code;
    if (parsed.payloadStart > 0)
        reply->payload = payload;
    return true;
}

Reply FirmwareLink::request(const std::string& verbAndArguments,
                            std::chrono::milliseconds timeout) {
    const std::uint16_t seq = nextSeq_++;
    const auto start = std::chrono::steady_clock::now();
    port_->write(sealed(std::to_string(seq) + " " + verbAndArguments));
    ++health_.commands;
    Reply reply;
    const auto deadline = start + timeout;
    while (!reply.answered) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0)
            break;
        if (auto line = port_->readLine(left))
            handleLine(*line, seq, &reply);
    }
    if (!reply.answered) {
        ++health_.timeouts;
        return reply;
    }
    reply.roundTripS =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    health_.lastRoundTripS = reply.roundTripS;
    if (!reply.ok)
        ++health_.errors;
    if (reply.ok && verbAndArguments == "CLEAR")
        lastAlarm_ = 0;
    return reply;
}

Reply FirmwareLink::setPulses(const std::array<double, 3>& pulsesUs,
                              std::chrono::milliseconds timeout) {
    return request(setCommand(pulsesUs), timeout);
}

void FirmwareLink::sendSetpoint(const std::array<double, 3>& pulsesUs) {
    const std::uint16_t seq = nextSeq_++;
    port_->write(sealed(std::to_string(seq) + " " + setCommand(pulsesUs)));
    outstanding_.push_back({seq, std::chrono::steady_clock::now()});
    ++health_.streamed;
    ++health_.commands;
}

void FirmwareLink::collectReplies(std::chrono::milliseconds wait,
                                  std::chrono::milliseconds timeout) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + wait;
    while (true) {
        while (!outstanding_.empty() && Clock::now() - outstanding_.front().sent > timeout) {
            outstanding_.pop_front();  // replies come in order: an older one is lost
            ++health_.misses;
        }
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        if (left.count() <= 0)
            return;
        const auto line = port_->readLine(left);
        if (!line)
            continue;
        // A push is handled once, whether or not replies are awaited.
        if (outstanding_.empty() || line->empty() || line->front() == '!') {
            handleLine(*line, std::nullopt, nullptr);
            continue;
        }
        for (auto it = outstanding_.begin(); it != outstanding_.end(); ++it) {
            Reply reply;
            if (!handleLine(*line, it->seq, &reply))
                continue;
            health_.lastRoundTripS = std::chrono::duration<double>(Clock::now() - it->sent).count();
            if (reply.ok) {
                ++health_.streamedOk;
            } else {
                ++health_.errors;
                if (reply.errorCode == BP_ERR_ALARM)
                    ++health_.refusedInAlarm;
            }
            outstanding_.erase(outstanding_.begin(), it + 1);
            break;
        }
    }
}

void FirmwareLink::sendStop() {
    port_->writeUrgentByte(static_cast<char>(BP_STOP_BYTE));
}

void FirmwareLink::pollPushes(std::chrono::milliseconds wait) {
    const auto deadline = std::chrono::steady_clock::now() + wait;
    while (true) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0)
            return;
        if (auto line = port_->readLine(left))
            handleLine(*line, std::nullopt, nullptr);
    }
}

}  // namespace ballplate::link
