#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../run_ballplate.hpp"
#include "../test_paths.hpp"
#include "run_json.hpp"

// `ik` and `fk`: the rig's kinematics from the command line.
namespace {

using ballplate::testing::Outcome;
using ballplate::testing::runBallplate;
using ballplate::testing::runJson;

TEST(Cli, IkPrintsServoAnglesAndTheirNormalError) {
    const auto thesis = runJson("ik --alpha 10 --beta 0 --method thesis");
    EXPECT_NEAR(thesis["servo_deg"][0].get<double>(), 40.97, 0.005);
    EXPECT_NEAR(thesis["servo_deg"][1].get<double>(), 25.22, 0.005);
    EXPECT_NEAR(thesis["normal_error_deg"].get<double>(), 0.41, 0.01);
    const auto exact = runJson("ik --alpha 10 --beta 0");
    EXPECT_LT(exact["normal_error_deg"].get<double>(), 1e-6);
    EXPECT_TRUE(exact["reachable"].get<bool>());
    EXPECT_EQ(exact["pulse_us"].size(), 3u);
}

TEST(Cli, IkOfAnUnreachablePoseFailsWithTheReason) {
    const Outcome o = runBallplate("ik --alpha 10 --beta 0 --height 30");
    EXPECT_NE(o.exitCode, 0);
    EXPECT_NE(o.out.find("unreachable"), std::string::npos) << o.out;
}

// (20°, 20°) is 28° from level: past the rig file's 20°, and under a 35° limit past servo 3's
// pulse range. Either way the angles are still given.
TEST(Cli, IkOutsideTheTiltLimitOrTheServoRangeSaysSoButStillAnswers) {
    const auto out = runJson("ik --alpha 20 --beta 20");
    EXPECT_FALSE(out["reachable"].get<bool>());
    EXPECT_TRUE(out["pulse_us"].is_null());
    EXPECT_NE(out["limit"].get<std::string>().find("from level"), std::string::npos);
    EXPECT_EQ(out["servo_deg"].size(), 3u);
    nlohmann::json rig;
    std::ifstream(ballplate::testing::sourcePath("calib/rig.json")) >> rig;
    rig["limits"]["tilt_limit_deg"] = 35.0;
    const std::string wide = ballplate::testing::scratchPath("wide_limit_rig.json");
    std::ofstream(wide) << rig.dump(2);
    const auto servo = runJson("ik --alpha 20 --beta 20 --rig " + wide);
    EXPECT_FALSE(servo["reachable"].get<bool>());
    EXPECT_NE(servo["limit"].get<std::string>().find("servo 3"), std::string::npos);
}

TEST(Cli, FkInvertsIk) {
    const auto ik = runJson("ik --alpha 7 --beta -4");
    const auto& s = ik["servo_deg"];
    const auto fk =
        runJson("fk --servo " + std::to_string(s[0].get<double>()) + " " +
                std::to_string(s[1].get<double>()) + " " + std::to_string(s[2].get<double>()));
    EXPECT_NEAR(fk["alpha_deg"].get<double>(), 7.0, 1e-4);
    EXPECT_NEAR(fk["beta_deg"].get<double>(), -4.0, 1e-4);
    EXPECT_NEAR(fk["height_cm"].get<double>(), 10.0, 1e-4);
    for (const char* key : {"x_cm", "y_cm", "yaw_deg"})
        EXPECT_TRUE(fk.contains(key));
}

}  // namespace
