// Older file formats are read through their history of steps, each leaving a note; newer ones
// and ones older than the history are refused, saying which.
#include "ballplate/config/schema_upgrade.hpp"

#include <gtest/gtest.h>

#include "ballplate/common/event_log.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/twin/scenario.hpp"

namespace ballplate::config {
namespace {

// The notes logged while `read` runs.
template <typename Read>
std::vector<std::string> notesDuring(Read read) {
    std::vector<std::string> notes;
    const int id = common::EventLog::global().addListener([&](const common::LogEvent& event) {
        if (event.category == "files")
            notes.push_back(event.message);
    });
    read();
    common::EventLog::global().removeListener(id);
    return notes;
}

// A made-up history: version 2 renamed a key, version 3 split a value in two.
const std::vector<SchemaStep> kHistory = {
    {1, "kp_deg_cm is kp_deg_per_cm",
     [](nlohmann::json& j) {
         j["kp_deg_per_cm"] = j["kp_deg_cm"];
         j.erase("kp_deg_cm");
     }},
    {2, "gain split per axis",
     [](nlohmann::json& j) {
         j["x"] = j["y"] = j["kp_deg_per_cm"];
         j.erase("kp_deg_per_cm");
     }},
};

TEST(SchemaUpgrade, AnOlderFileIsBroughtUpStepByStepWithANoteForEach) {
    nlohmann::json file = {{"schema_version", 1}, {"kp_deg_cm", 0.7}};
    int written = 0;
    const auto notes =
        notesDuring([&] { written = upgradeSchema(file, "profile", "old.json", 3, kHistory); });
    EXPECT_EQ(written, 1);
    EXPECT_EQ(file, nlohmann::json({{"schema_version", 3}, {"x", 0.7}, {"y", 0.7}}));
    ASSERT_EQ(notes.size(), 2u);
    EXPECT_NE(notes[0].find("old.json: profile version 1 read as version 2 (kp_deg_cm is"),
              std::string::npos)
        << notes[0];
    EXPECT_NE(notes[1].find("version 2 read as version 3"), std::string::npos) << notes[1];
}

TEST(SchemaUpgrade, ACurrentFileIsLeftAsItIsWithoutANote) {
    nlohmann::json file = {{"schema_version", 3}, {"x", 1.0}};
    const nlohmann::json before = file;
    const auto notes =
        notesDuring([&] { upgradeSchema(file, "profile", "new.json", 3, kHistory); });
    EXPECT_EQ(file, before);
    EXPECT_TRUE(notes.empty());
}

TEST(SchemaUpgrade, NewerOrUnknownVersionsAreRefusedSayingWhy) {
    auto refusal = [](nlohmann::json file) {
        try {
            upgradeSchema(file, "profile", "f.json", 3, kHistory);
        } catch (const ConfigError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(refusal({{"schema_version", 4}}).find("written by a newer ballplate"),
              std::string::npos);
    EXPECT_NE(refusal({{"schema_version", 0}}).find("reads profile versions 1 to 3"),
              std::string::npos);
    EXPECT_NE(refusal({{"version", 3}}).find("schema_version"), std::string::npos);
}

TEST(SchemaUpgrade, AVersion1ScenarioIsReadAsVersion2WithANote) {
    const nlohmann::json v1 = nlohmann::json::parse(
        R"({"schema_version": 1, "duration_s": 2.0, "setpoints": [{"t_s": 1.0, "x_m": 0.02, "y_m": 0.0}]})");
    twin::Scenario scenario;
    const auto notes = notesDuring([&] { scenario = twin::parseScenario(v1, "old_step.json"); });
    EXPECT_DOUBLE_EQ(scenario.durationS, 2.0);
    ASSERT_FALSE(scenario.setpoints.empty());
    EXPECT_DOUBLE_EQ(scenario.setpoints.back().timeS, 1.0);
    EXPECT_DOUBLE_EQ(scenario.setpoints.back().xM, 0.02);
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].find("old_step.json: scenario version 1 read as version 2"),
              std::string::npos);
    // The shipped ones are current: reading them leaves no note.
    EXPECT_TRUE(notesDuring([] { (void)twin::resolveScenario("sequence"); }).empty());
}

}  // namespace
}  // namespace ballplate::config
