#include "cli_args.hpp"

#include <regex>
#include <sstream>

#include <cmath>
#include <cstdlib>

namespace ballplate::app {

CliArgs& CliArgs::option(const std::string& name, int valueCount) {
    declared_[name] = valueCount;
    return *this;
}

void CliArgs::parse(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) {
        const std::string name = argv[i];
        const auto it = declared_.find(name);
        if (it == declared_.end())
            throw UsageError("unknown argument '" + name + "'");
        if (values_.count(name))
            throw UsageError(name + " given twice");
        std::vector<std::string> values;
        for (int k = 0; k < it->second; ++k) {
            if (++i >= argc) {
                throw UsageError(name + " needs " + std::to_string(it->second) + " value(s)");
            }
            values.emplace_back(argv[i]);
        }
        values_[name] = values;
    }
}

const std::vector<std::string>& CliArgs::values(const std::string& name) const {
    const auto it = values_.find(name);
    if (it == values_.end())
        throw UsageError("missing " + name);
    return it->second;
}

std::string CliArgs::text(const std::string& name, const std::string& fallback) const {
    return has(name) ? values(name).at(0) : fallback;
}

double CliArgs::number(const std::string& name, int index) const {
    return parseNumber(values(name).at(index), name);
}

double CliArgs::numberOr(const std::string& name, double fallback) const {
    return has(name) ? number(name) : fallback;
}

bool wantsHelp(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h")
            return true;
    }
    return false;
}

double parseNumber(const std::string& text, const std::string& what) {
    // Decimal only: strtod would also take hex ("0x10"), "inf", "nan" and leading blanks.
    static const std::regex decimal(R"([+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?)");
    char* end = nullptr;
    const double value =
        std::regex_match(text, decimal) ? std::strtod(text.c_str(), &end) : std::nan("");
    if (text.empty() || !std::isfinite(value))
        throw UsageError(what + ": '" + text + "' is not a decimal number");
    return value;
}

long parseWholeNumber(const std::string& text, const std::string& what, long low, long high) {
    const double value = parseNumber(text, what);
    if (value != std::floor(value))
        throw UsageError(what + ": '" + text + "' is not a whole number");
    if (value < static_cast<double>(low) || value > static_cast<double>(high)) {
        throw UsageError(what + ": " + text + " is out of range [" + std::to_string(low) + ", " +
                         std::to_string(high) + "]");
    }
    return static_cast<long>(value);
}

long CliArgs::wholeIn(const std::string& name, long low, long high, int index) const {
    return parseWholeNumber(values(name).at(index), name, low, high);
}

double CliArgs::numberIn(const std::string& name, double low, double high, int index) const {
    const double value = number(name, index);
    if (value < low || value > high) {
        throw UsageError(name + ": " + values(name).at(index) + " is out of range [" +
                         formatNumber(low) + ", " + formatNumber(high) + "]");
    }
    return value;
}

std::string formatNumber(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
}

}  // namespace ballplate::app
