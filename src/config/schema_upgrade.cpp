#include "ballplate/config/schema_upgrade.hpp"

#include <algorithm>

#include "ballplate/common/event_log.hpp"
#include "ballplate/config/json_fields.hpp"

namespace ballplate::config {

int upgradeSchema(nlohmann::json& json, const std::string& what, const std::string& source,
                  int current, const std::vector<SchemaStep>& steps) {
    const int written = JsonFields(json, source).integer("schema_version");
    if (written > current)
        throw ConfigError(source + ": schema_version: " + what + " version " +
                          std::to_string(written) +
                          " was written by a newer ballplate (this one "
                          "reads up to version " +
                          std::to_string(current) + ")");
    const int oldest =
        steps.empty()
            ? current
            : std::min_element(steps.begin(), steps.end(), [](const auto& a, const auto& b) {
                  return a.from < b.from;
              })->from;
    if (written < oldest)
        throw ConfigError(source + ": schema_version: unsupported version " +
                          std::to_string(written) + " (this ballplate reads " + what +
                          " versions " + std::to_string(oldest) + " to " + std::to_string(current) +
                          ")");
    for (int version = written; version < current; ++version) {
        const auto step = std::find_if(steps.begin(), steps.end(),
                                       [&](const SchemaStep& s) { return s.from == version; });
        if (step == steps.end())
            throw ConfigError(source + ": schema_version: no way from " + what + " version " +
                              std::to_string(version) + " to " + std::to_string(version + 1));
        if (step->upgrade)
            step->upgrade(json);
        json["schema_version"] = version + 1;
        common::logEvent(common::LogLevel::Warning, "files",
                         source + ": " + what + " version " + std::to_string(version) +
                             " read as version " + std::to_string(version + 1) + " (" +
                             step->change + "); saving it writes the new version");
    }
    return written;
}

}  // namespace ballplate::config
