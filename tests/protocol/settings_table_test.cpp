// The firmware's settings table and PROTOCOL.md's say the same keys, ranges and defaults.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "../test_paths.hpp"
#include "ballplate/rig/firmware_settings.hpp"
#include "bp_settings_table.h"

namespace {

struct DocumentedSetting {
    long min = 0, max = 0;
    std::vector<long> defaults;
};

// "| `ch1`…`ch3` | 0 | 15 | 0, 1, 2 | meaning |" → {"ch", {0, 15, {0, 1, 2}}}.
std::map<std::string, DocumentedSetting> documentedSettings() {
    std::ifstream in(ballplate::testing::sourcePath("firmware/PROTOCOL.md"));
    std::map<std::string, DocumentedSetting> out;
    bool inSettings = false;
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("## ", 0) == 0)
            inSettings = line == "## Settings";
        if (!inSettings || line.rfind("| `", 0) != 0)
            continue;
        std::vector<std::string> cells;
        std::stringstream row(line.substr(1));
        for (std::string cell; std::getline(row, cell, '|');)
            cells.push_back(cell);
        if (cells.size() < 4)
            continue;
        std::string key = cells[0].substr(cells[0].find('`') + 1);
        key = key.substr(0, key.find('`'));
        if (!key.empty() && key.back() == '1')
            key.pop_back();  // `ch1`…`ch3`: one entry per servo
        DocumentedSetting s;
        s.min = std::stol(cells[1]);
        s.max = std::stol(cells[2]);
        std::stringstream defaults(cells[3]);
        for (std::string value; std::getline(defaults, value, ',');)
            s.defaults.push_back(std::stol(value));
        out[key] = s;
    }
    return out;
}

TEST(SettingsTable, ProtocolDocumentSaysWhatTheFirmwareChecks) {
    const auto documented = documentedSettings();
    EXPECT_EQ(documented.size(), static_cast<std::size_t>(BP_SETTING_COUNT));
    for (const bp_setting_key& key : BP_SETTING_KEYS) {
        const auto found = documented.find(key.name);
        ASSERT_NE(found, documented.end()) << key.name << " is not in PROTOCOL.md";
        EXPECT_EQ(found->second.min, key.min) << key.name;
        EXPECT_EQ(found->second.max, key.max) << key.name;
        const std::size_t count = key.perServo ? 3 : 1;
        ASSERT_EQ(found->second.defaults.size(), count) << key.name;
        for (std::size_t i = 0; i < count; ++i)
            EXPECT_EQ(found->second.defaults[i], key.defaults[i]) << key.name << " servo " << i;
        EXPECT_GE(key.defaults[0], key.min) << key.name;
        EXPECT_LE(key.defaults[0], key.max) << key.name;
    }
}

TEST(SettingsTable, TheHostListsEveryKeyOnce) {
    const auto keys = ballplate::rig::firmwareSettingKeys();
    EXPECT_EQ(keys.size(), 22u);  // six per-servo settings × 3, and four of the board
    EXPECT_EQ(keys.front(), "ch1");
    EXPECT_EQ(keys[2], "ch3");
    EXPECT_EQ(keys.back(), "boot");
}

}  // namespace
