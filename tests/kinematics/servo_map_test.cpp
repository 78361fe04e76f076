#include <gtest/gtest.h>

#include <cmath>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/servo_map.hpp"

namespace ballplate::kinematics {
namespace {

ServoCalibration servo(double hornLevelDeg, int direction) {
    return {0, hornLevelDeg, direction, 500.0, 2000.0 / 180.0, 550.0, 2450.0};
}

TEST(ServoMap, TrimAndDirectionShiftTheShaftAngle) {
    const ServoMap map({servo(22.0, 1), servo(10.0, 1), servo(170.0, -1)});
    // Horn level (γ = 0) on servo 1 is shaft 22°, i.e. 500 + 22·11.11 µs.
    EXPECT_NEAR(map.pulseUsFor(0, 0.0).value(), 500.0 + 22.0 * 2000.0 / 180.0, 1e-9);
    // A mirrored servo lowers its shaft angle to raise the horn.
    EXPECT_NEAR(map.pulseUsFor(2, degToRad(30.0)).value(), 500.0 + 140.0 * 2000.0 / 180.0, 1e-9);
}

TEST(ServoMap, PulseToAngleInvertsAngleToPulse) {
    const ServoMap map({servo(22.0, 1), servo(10.0, 1), servo(170.0, -1)});
    for (int leg = 0; leg < 3; ++leg) {
        const double angle = degToRad(27.3);
        EXPECT_NEAR(map.servoRadFor(leg, map.pulseUsFor(leg, angle).value()), angle, 1e-12);
    }
}

TEST(ServoMap, OutOfRangeOrNaNIsRefusedNamingTheServo) {
    const ServoMap map({servo(22.0, 1), servo(10.0, 1), servo(12.0, 1)});
    const auto low = map.pulseUsFor(1, degToRad(-10.0));  // shaft 0° → 500 µs < 550 µs
    ASSERT_FALSE(low.ok());
    EXPECT_NE(low.error().find("servo 2"), std::string::npos) << low.error();
    EXPECT_FALSE(map.pulseUsFor(0, std::nan("")).ok());
    EXPECT_FALSE(map.pulsesUsFor({0.5, std::nan(""), 0.5}).ok());
}

TEST(ServoMap, RangeFollowsThePulseLimits) {
    const ServoMap map({servo(22.0, 1), servo(10.0, 1), servo(170.0, -1)});
    const auto range = map.servoRangeRad(0);
    EXPECT_NEAR(radToDeg(range[0]), 50.0 / (2000.0 / 180.0) - 22.0, 1e-9);
    EXPECT_NEAR(radToDeg(range[1]), 1950.0 / (2000.0 / 180.0) - 22.0, 1e-9);
}

}  // namespace
}  // namespace ballplate::kinematics
