#include "ballplate/config/json_fields.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "ballplate/common/small_file.hpp"

namespace ballplate::config {

namespace {

// Deeper than any file of ours; a deeper one is an attack or an accident, not a setting.
constexpr int kMaxJsonDepth = 32;

std::string joined(const std::vector<std::string>& keys) {
    std::string path;
    for (const auto& key : keys) {
        if (key.empty())
            continue;
        path += (path.empty() ? "" : ".") + key;
    }
    return path;
}

}  // namespace

nlohmann::json parseJsonText(const std::string& text, const std::string& sourceName) {
    // The keys on the way to where the parser is, so an error can name its field.
    std::vector<std::string> keys;
    auto watch = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& value) {
        if (depth > kMaxJsonDepth)
            throw ConfigError(sourceName + ": nested more than " + std::to_string(kMaxJsonDepth) +
                              " levels deep");
        if (event == nlohmann::json::parse_event_t::key) {
            keys.resize(static_cast<std::size_t>(std::max(depth, 1)));
            keys.back() = value.get<std::string>();
        } else if (event == nlohmann::json::parse_event_t::object_end ||
                   event == nlohmann::json::parse_event_t::array_end) {
            keys.resize(static_cast<std::size_t>(std::max(depth, 0)));
        }
        return true;
    };
    try {
        return nlohmann::json::parse(text, watch);
    } catch (const nlohmann::json::parse_error& e) {
        const std::string where = joined(keys);
        throw ConfigError(sourceName + ": not valid JSON (byte " + std::to_string(e.byte) + ")" +
                          (where.empty() ? "" : " after " + where));
    } catch (const nlohmann::json::out_of_range&) {
        const std::string where = joined(keys);
        throw ConfigError(sourceName + ": " + (where.empty() ? "a number" : where) +
                          ": number too large for a double");
    }
}

nlohmann::json readJsonFile(const std::string& path) {
    const SmallFile file = readSmallFile(path, kMaxConfigFileBytes);
    switch (file.problem) {
        case SmallFile::Problem::Missing:
            throw ConfigError(path + ": cannot open file (no such file)");
        case SmallFile::Problem::NotRegular:
            throw ConfigError(path + ": not a regular file (a directory or a device)");
        case SmallFile::Problem::TooLarge:
            throw ConfigError(path + ": too large for a settings file (" +
                              std::to_string(file.bytes) + " bytes, at most " +
                              std::to_string(kMaxConfigFileBytes) + ")");
        case SmallFile::Problem::Unreadable:
            throw ConfigError(path + ": cannot open file");
        case SmallFile::Problem::None:
            break;
    }
    return parseJsonText(file.text, path);
}

void writeFileAtomically(const std::string& path, const std::string& content) {
    const std::string temporary = path + ".tmp";
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out)
            throw ConfigError(path + ": cannot write file");
        out << content;
        out.flush();
        if (!out)
            throw ConfigError(path + ": write failed");
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        std::remove(temporary.c_str());
        throw ConfigError(path + ": cannot replace file");
    }
}

JsonFields::JsonFields(const nlohmann::json& object, std::string file, std::string path)
    : object_(&object), file_(std::move(file)), path_(std::move(path)) {
    if (!object.is_object()) {
        throw ConfigError(file_ + ": " + (path_.empty() ? std::string("(root)") : path_) +
                          ": must be an object");
    }
}

std::string JsonFields::fieldPath(const std::string& key) const {
    if (key.empty())
        return path_.empty() ? std::string("(root)") : path_;
    return path_.empty() ? key : path_ + "." + key;
}

void JsonFields::fail(const std::string& key, const std::string& problem) const {
    throw ConfigError(file_ + ": " + fieldPath(key) + ": " + problem);
}

bool JsonFields::has(const std::string& key) const {
    seen_.insert(key);
    return object_->contains(key);
}

const nlohmann::json& JsonFields::require(const std::string& key) const {
    seen_.insert(key);
    auto it = object_->find(key);
    if (it == object_->end())
        fail(key, "missing");
    return *it;
}

double JsonFields::number(const std::string& key) const {
    const auto& value = require(key);
    if (!value.is_number())
        fail(key, "must be a number");
    const double number = value.get<double>();
    if (!std::isfinite(number))
        fail(key, "must be finite");
    return number;
}

double JsonFields::numberOr(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
}

double JsonFields::positive(const std::string& key) const {
    const double value = number(key);
    if (!(value > 0.0))
        fail(key, "must be positive (got " + std::to_string(value) + ")");
    return value;
}

int JsonFields::integer(const std::string& key) const {
    const auto& value = require(key);
    if (!value.is_number_integer())
        fail(key, "must be a whole number");
    // Read wide, then checked: get<int>() would wrap 4294967299 to 3.
    const bool fits =
        value.is_number_unsigned()
            ? value.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX)
            : value.get<std::int64_t>() >= INT_MIN && value.get<std::int64_t>() <= INT_MAX;
    if (!fits)
        fail(key, "is too large a whole number (" + value.dump() + ")");
    return value.get<int>();
}

double JsonFields::numberIn(const std::string& key, double low, double high,
                            const std::string& unit) const {
    const double value = number(key);
    if (value < low || value > high) {
        char text[160];
        std::snprintf(text, sizeof text, "must be within %g..%g %s (got %g)", low, high,
                      unit.c_str(), value);
        fail(key, text);
    }
    return value;
}

double JsonFields::numberInOr(const std::string& key, double fallback, double low, double high,
                              const std::string& unit) const {
    return has(key) ? numberIn(key, low, high, unit) : fallback;
}

int JsonFields::integerIn(const std::string& key, int low, int high) const {
    const int value = integer(key);
    if (value < low || value > high) {
        fail(key, "must be within " + std::to_string(low) + ".." + std::to_string(high) + " (got " +
                      std::to_string(value) + ")");
    }
    return value;
}

int JsonFields::integerOr(const std::string& key, int fallback) const {
    return has(key) ? integer(key) : fallback;
}

std::string JsonFields::text(const std::string& key) const {
    const auto& value = require(key);
    if (!value.is_string())
        fail(key, "must be a string");
    return value.get<std::string>();
}

std::string JsonFields::textOr(const std::string& key, const std::string& fallback) const {
    return has(key) ? text(key) : fallback;
}

bool JsonFields::booleanOr(const std::string& key, bool fallback) const {
    if (!has(key))
        return fallback;
    const auto& value = require(key);
    if (!value.is_boolean())
        fail(key, "must be true or false");
    return value.get<bool>();
}

JsonFields JsonFields::object(const std::string& key) const {
    const auto& value = require(key);
    if (!value.is_object())
        fail(key, "must be an object");
    return JsonFields(value, file_, fieldPath(key));
}

std::vector<JsonFields> JsonFields::objects(const std::string& key) const {
    const auto& value = require(key);
    if (!value.is_array())
        fail(key, "must be an array");
    std::vector<JsonFields> result;
    for (std::size_t i = 0; i < value.size(); ++i) {
        const std::string itemPath = fieldPath(key) + "[" + std::to_string(i) + "]";
        if (!value[i].is_object())
            throw ConfigError(file_ + ": " + itemPath + ": must be an object");
        result.emplace_back(value[i], file_, itemPath);
    }
    return result;
}

std::vector<JsonFields> JsonFields::objectsOr(const std::string& key) const {
    return has(key) ? objects(key) : std::vector<JsonFields>{};
}

std::vector<double> JsonFields::numbers(const std::string& key) const {
    const auto& value = require(key);
    if (!value.is_array())
        fail(key, "must be an array of numbers");
    std::vector<double> result;
    for (const auto& item : value) {
        if (!item.is_number() || !std::isfinite(item.get<double>())) {
            fail(key, "must be an array of finite numbers");
        }
        result.push_back(item.get<double>());
    }
    return result;
}

void JsonFields::requireSchemaVersion(int expected) const {
    const int version = integer("schema_version");
    if (version > expected)
        fail("schema_version", "version " + std::to_string(version) +
                                   " was written by a newer ballplate (this one reads up to "
                                   "version " +
                                   std::to_string(expected) + ")");
    if (version != expected) {
        fail("schema_version", "unsupported version " + std::to_string(version) + " (expected " +
                                   std::to_string(expected) + ")");
    }
}

namespace {

// Edits (insert, delete, replace, swap two neighbours) that turn `a` into `b`.
std::size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
    for (std::size_t i = 0; i <= a.size(); ++i)
        d[i][0] = i;
    for (std::size_t j = 0; j <= b.size(); ++j)
        d[0][j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t replace = d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, replace});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[a.size()][b.size()];
}

}  // namespace

std::string JsonFields::nearestKnownKey(const std::string& key) const {
    // Close enough to be a slip: a third of the longer name, at least two edits.
    std::string best;
    std::size_t bestDistance = 0;
    for (const std::string& known : seen_) {
        const std::size_t distance = editDistance(key, known);
        const std::size_t allowed =
            std::max<std::size_t>(2, std::max(key.size(), known.size()) / 3);
        if (distance <= allowed && (best.empty() || distance < bestDistance)) {
            best = known;
            bestDistance = distance;
        }
    }
    return best;
}

void JsonFields::rejectUnknownKeys() const {
    for (auto it = object_->begin(); it != object_->end(); ++it) {
        if (seen_.count(it.key()) != 0)
            continue;
        const std::string nearest = nearestKnownKey(it.key());
        fail(it.key(),
             nearest.empty() ? "unknown field" : "unknown field; did you mean '" + nearest + "'?");
    }
}

}  // namespace ballplate::config
