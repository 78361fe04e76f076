#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballplate::app {

/// A command line that cannot be understood; main prints it with the usage hint.
class UsageError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// Parses `--name value…` options against a declared list; anything else is a UsageError.
class CliArgs {
  public:
    /// Declares an option taking `valueCount` values (0 for a flag).
    CliArgs& option(const std::string& name, int valueCount);
    /// Parses argv[first..argc); throws UsageError on unknown options or missing values.
    void parse(int argc, char** argv, int first);

    bool has(const std::string& name) const { return values_.count(name) > 0; }
    /// The option's values (throws UsageError if absent).
    const std::vector<std::string>& values(const std::string& name) const;
    /// The option's single value, or `fallback`.
    std::string text(const std::string& name, const std::string& fallback) const;
    /// The option's value number `index` as a finite number (UsageError otherwise).
    double number(const std::string& name, int index = 0) const;
    /// number(), refused as a usage error outside [low, high].
    double numberIn(const std::string& name, double low, double high, int index = 0) const;
    /// The option's whole-number value within [low, high]; a fraction is a UsageError, never
    /// truncated.
    long wholeIn(const std::string& name, long low, long high, int index = 0) const;
    /// The option's single value as a number, or `fallback` when absent.
    double numberOr(const std::string& name, double fallback) const;

  private:
    std::map<std::string, int> declared_;
    std::map<std::string, std::vector<std::string>> values_;
};

/// True when argv[first..argc) asks for --help or -h.
bool wantsHelp(int argc, char** argv, int first = 2);
/// A number as people read it ("0.5", "20").
std::string formatNumber(double value);

/// A finite number from `text`, or UsageError naming `what`.
double parseNumber(const std::string& text, const std::string& what);
/// A whole decimal number within [low, high]; a fraction or a value outside is a UsageError
/// naming `what` (never truncated or wrapped).
long parseWholeNumber(const std::string& text, const std::string& what, long low, long high);

}  // namespace ballplate::app
