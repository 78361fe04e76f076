#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballplate::config {

/// A configuration or data file that cannot be used; the message names the file and field.
class ConfigError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// The largest settings file read (rig, profile, scenario, board): ours are a few KiB.
inline constexpr std::uintmax_t kMaxConfigFileBytes = 1 << 20;

/// Parses a whole JSON file; throws ConfigError naming the file on I/O or syntax errors, and
/// before reading anything if it is not a regular file or is over kMaxConfigFileBytes.
nlohmann::json readJsonFile(const std::string& path);

/// Parses JSON text that came from `sourceName`; throws ConfigError naming it (and the field
/// where it could tell) on syntax errors, numbers too large for a double, or nesting deeper
/// than 32 levels.
nlohmann::json parseJsonText(const std::string& text, const std::string& sourceName);

/// Writes `content` to `path` through a temporary file and a rename, so readers never see half.
void writeFileAtomically(const std::string& path, const std::string& content);

/// Typed access to one JSON object; every error names the file and the dotted field path.
class JsonFields {
  public:
    /// Wraps `object` found at `path` ("" for the root) inside `file`.
    JsonFields(const nlohmann::json& object, std::string file, std::string path = "");

    /// True when the key is present.
    bool has(const std::string& key) const;
    /// A required finite number.
    double number(const std::string& key) const;
    /// An optional finite number.
    double numberOr(const std::string& key, double fallback) const;
    /// A required finite number that must be > 0.
    double positive(const std::string& key) const;
    /// A required finite number within [low, high]; the refusal names the range and `unit`.
    double numberIn(const std::string& key, double low, double high, const std::string& unit) const;
    /// An optional finite number within [low, high] (the fallback when absent).
    double numberInOr(const std::string& key, double fallback, double low, double high,
                      const std::string& unit) const;
    /// A required whole number.
    int integer(const std::string& key) const;
    /// A required whole number within [low, high].
    int integerIn(const std::string& key, int low, int high) const;
    /// An optional whole number.
    int integerOr(const std::string& key, int fallback) const;
    /// A required string.
    std::string text(const std::string& key) const;
    /// An optional string.
    std::string textOr(const std::string& key, const std::string& fallback) const;
    /// An optional boolean.
    bool booleanOr(const std::string& key, bool fallback) const;
    /// A required nested object.
    JsonFields object(const std::string& key) const;
    /// A required array of objects.
    std::vector<JsonFields> objects(const std::string& key) const;
    /// An optional array of objects (empty when absent).
    std::vector<JsonFields> objectsOr(const std::string& key) const;
    /// A required array of finite numbers.
    std::vector<double> numbers(const std::string& key) const;

    /// Throws unless the object's "schema_version" equals `expected`.
    void requireSchemaVersion(int expected) const;
    /// Throws if the object has keys that no accessor asked for (catches typos), naming the
    /// nearest key the reader knows when one is a likely slip ("did you mean 'kp_deg_per_cm'?").
    void rejectUnknownKeys() const;
    /// Throws ConfigError "<file>: <path.key>: <problem>".
    [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

    /// The dotted path of `key` inside the file.
    std::string fieldPath(const std::string& key) const;
    /// The raw JSON object.
    const nlohmann::json& raw() const { return *object_; }

  private:
    const nlohmann::json& require(const std::string& key) const;
    // The asked-for key nearest `key` in edits, if close enough to be a slip; else "".
    std::string nearestKnownKey(const std::string& key) const;

    const nlohmann::json* object_;
    std::string file_;
    std::string path_;
    mutable std::set<std::string> seen_;
};

}  // namespace ballplate::config
