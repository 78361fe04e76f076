#include <iostream>
#include <nlohmann/json.hpp>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/session_log.hpp"
#include "commands.hpp"

namespace ballplate::app {
namespace {

constexpr const char* kPathsHelp = R"(usage: ballplate paths

Prints, as JSON, where the program finds its shipped data and keeps the user's files, and which
file each shipped name resolves to (a copy in the user's data folder comes first).
)";

// The shipped files an operator most often asks about.
constexpr const char* kShippedFiles[] = {"calib/rig.json", "calib/plate_board.json",
                                         "calib/twin_camera.yml", "assets/plate_sticker.png",
                                         config::kShippedFirmwareHex};

}  // namespace

int runPathsCommand(int argc, char** argv) {
    if (wantsHelp(argc, argv, 2)) {
        std::cout << kPathsHelp;
        return 0;
    }
    CliArgs args;
    args.parse(argc, argv, 2);
    nlohmann::ordered_json out;
    out["program_data"] = config::programDataDir().string();
    out["user_data"] = config::userDataDir().string();
    out["user_config"] = config::userConfigDir().string();
    out["session_logs"] = config::sessionLogFolder().string();
    nlohmann::ordered_json files = nlohmann::ordered_json::object();
    for (const char* name : kShippedFiles) {
        const std::string found = config::findDataFile(name);
        files[name] =
            found == name ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(found);
    }
    out["files"] = files;
    std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace ballplate::app
