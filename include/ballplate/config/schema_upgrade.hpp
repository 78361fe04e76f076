#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ballplate::config {

/// One step of a file format's history: turns a file of version `from` into version `from + 1`
/// and says what changed, for the note an upgraded file leaves.
struct SchemaStep {
    int from = 1;
    std::string change;                            ///< what version from + 1 changed
    std::function<void(nlohmann::json&)> upgrade;  ///< empty when the old file reads as is
};

/// Reads `json`'s "schema_version" (a file of the kind `what`, from `source`) and applies the
/// `steps` that bring it to `current`, logging a note for each (the event log's "files"
/// category, at warning). Returns the version the file was written in. Throws ConfigError for
/// a missing version, one newer than `current` ("written by a newer ballplate") or one older
/// than the history knows.
int upgradeSchema(nlohmann::json& json, const std::string& what, const std::string& source,
                  int current, const std::vector<SchemaStep>& steps);

}  // namespace ballplate::config
