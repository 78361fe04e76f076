#include "ballplate/pipeline/gains_file.hpp"

#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/settings_json.hpp"

namespace ballplate::pipeline {
namespace {

struct GainsFile {
    control::ControllerGains gains;
    std::string note;
};

GainsFile readGainsFile(const std::string& path) {
    const nlohmann::json json = config::readJsonFile(path);  // the fields refer to it
    const config::JsonFields root(json, path);
    root.requireSchemaVersion(kGainsFileSchemaVersion);
    GainsFile file{gainsFrom(root.object("gains")), root.textOr("note", "")};
    root.rejectUnknownKeys();
    return file;
}

}  // namespace

void saveGainsFile(const std::string& path, const control::ControllerGains& gains,
                   const std::string& note) {
    nlohmann::json root = {{"schema_version", kGainsFileSchemaVersion},
                           {"gains", gainsJson(gains)}};
    if (!note.empty())
        root["note"] = note;
    config::writeFileAtomically(path, root.dump(2) + "\n");
}

control::ControllerGains loadGainsFile(const std::string& path) {
    return readGainsFile(path).gains;
}

std::string gainsFileNote(const std::string& path) {
    return readGainsFile(path).note;
}

}  // namespace ballplate::pipeline
