#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/link/firmware_link.hpp"
#include "ballplate/rig/firmware_settings.hpp"
#include "bp_codes.h"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kLinkHelp = R"(usage: ballplate link --port PORT ACTION
       ballplate ports

Talks to the ballplate firmware, for bench bring-up. ACTION is one of:
  ping                 check the firmware answers
  status               state, alarm, pulses, uptime
  level                ease the servos to neutral
  clear                clear an alarm
  stop                 send the realtime stop byte at once, without a handshake: the
                       firmware raises alarm 2 and eases the plate to neutral
  set S1 S2 S3         send three pulses in us (servo 1 to 3)
  settings             list every firmware setting
  settings KEY=VALUE…  change settings and store them in EEPROM
  settings --from-rig  write what the rig file implies (channels, pulse ranges, level
                       neutral pulses; direction +1, no trim) and store it; --rig FILE
                       names the rig file (default calib/rig.json)
Each prints JSON; a refused command or a silent firmware exits non-zero.
)";

nlohmann::json replyJson(const link::Reply& reply) {
    nlohmann::json out{{"answered", reply.answered}, {"ok", reply.ok}};
    if (!reply.ok && reply.answered)
        out["error"] = reply.errorCode;
    if (!reply.payload.empty())
        out["payload"] = reply.payload;
    if (reply.answered)
        out["round_trip_ms"] = 1000.0 * reply.roundTripS;
    return out;
}

int finish(const nlohmann::json& out, bool ok) {
    std::cout << out.dump(2) << "\n";
    return ok ? 0 : 3;
}

int settingsFromRig(link::FirmwareLink& firmware, const config::RigConfig& rig) {
    const auto expected = rig::firmwareSettingsFor(rig);
    nlohmann::json out;
    out["differed"] = rig::compareFirmwareSettings(firmware, expected);
    rig::writeFirmwareSettings(firmware, expected);
    out["still_differ"] = rig::compareFirmwareSettings(firmware, expected);
    for (const auto& [key, value] : expected)
        out["written"][key] = value;
    out["saved"] = true;
    return finish(out, out["still_differ"].empty());
}

// The stop byte on the wire now: no banner, no HELLO, so it works on a firmware in any state,
// and no lock, so it gets through while the window holds the port.
int stopAction(const std::string& port) {
    link::SerialPort wire(port, 115200, link::PortAccess::Shared);
    wire.writeUrgentByte(static_cast<char>(BP_STOP_BYTE));
    return finish({{"port", port}, {"sent", "stop"}}, true);
}

// KEY=VALUE assignments, checked before any port is opened.
std::vector<std::pair<std::string, long>> parseAssignments(
    const std::vector<std::string>& assignments) {
    std::vector<std::pair<std::string, long>> parsed;
    for (const auto& assignment : assignments) {
        const auto equals = assignment.find('=');
        if (equals == std::string::npos)
            throw UsageError("settings: expected KEY=VALUE, got '" + assignment + "'");
        const std::string key = assignment.substr(0, equals);
        // Every firmware setting fits 32 bits (the oscillator, in Hz, the largest); the firmware
        // refuses what is outside each setting's own range.
        parsed.emplace_back(
            key, parseWholeNumber(assignment.substr(equals + 1), key, -2147483648L, 2147483647L));
    }
    return parsed;
}

int settingsAction(link::FirmwareLink& firmware, const std::vector<std::string>& assignments) {
    nlohmann::json out;
    if (assignments.empty()) {
        for (const std::string& key : rig::firmwareSettingKeys()) {
            out[key] = rig::readFirmwareSetting(firmware, key);
        }
        return finish(out, true);
    }
    for (const auto& [key, value] : parseAssignments(assignments)) {
        const link::Reply reply = firmware.request("PUT " + key + " " + std::to_string(value));
        if (!reply.ok)
            return finish({{"key", key}, {"reply", replyJson(reply)}}, false);
        out[key] = value;
    }
    const link::Reply saved = firmware.request("SAVE", std::chrono::milliseconds(500));
    out["saved"] = saved.ok;
    return finish(out, saved.ok);
}

}  // namespace

int runPortsCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kLinkHelp;
        return 0;
    }
    std::cout << nlohmann::json(link::listSerialPorts()).dump(2) << "\n";
    return 0;
}

int runLinkCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv)) {
        std::cout << kLinkHelp;
        return 0;
    }
    if (argc < 5 || std::string(argv[2]) != "--port")
        throw UsageError("link needs --port PORT ACTION");
    const std::string port = argv[3];
    const std::string action = argv[4];
    std::vector<std::string> rest(argv + 5, argv + argc);
    if (action == "stop") {
        if (!rest.empty())
            throw UsageError("stop takes no arguments");
        return stopAction(port);
    }
    std::optional<config::RigConfig> rigFromFile;
    if (action == "settings" && !rest.empty() && rest.front() == "--from-rig") {
        std::string rigPath = config::findDataFile("calib/rig.json");
        if (rest.size() == 3 && rest[1] == "--rig")
            rigPath = rest[2];
        else if (rest.size() != 1)
            throw UsageError("settings --from-rig takes only --rig FILE");
        rigFromFile = config::loadRigConfig(rigPath);
    }

    if (action == "settings" && !rigFromFile)
        (void)parseAssignments(rest);  // a bad value is refused before the board is touched
    link::FirmwareLink firmware(port);
    if (rigFromFile)
        return settingsFromRig(firmware, *rigFromFile);
    nlohmann::json out{{"port", port},
                       {"firmware", firmware.banner().firmwareVersion},
                       {"protocol", firmware.banner().protocolVersion}};
    link::Reply reply;
    if (action == "ping" || action == "status" || action == "level" || action == "clear") {
        if (!rest.empty())
            throw UsageError(action + " takes no arguments");
        std::string verb = action;
        for (char& c : verb)
            c = static_cast<char>(std::toupper(c));
        reply = firmware.request(verb);
    } else if (action == "set") {
        if (rest.size() != 3)
            throw UsageError("set needs three pulses in us");
        reply = firmware.setPulses(
            {parseNumber(rest[0], "S1"), parseNumber(rest[1], "S2"), parseNumber(rest[2], "S3")});
    } else if (action == "settings") {
        return settingsAction(firmware, rest);
    } else {
        throw UsageError("unknown link action '" + action + "'");
    }
    out["reply"] = replyJson(reply);
    if (firmware.lastAlarm() != 0)
        out["alarm"] = firmware.lastAlarm();
    return finish(out, reply.ok);
}

}  // namespace ballplate::app
