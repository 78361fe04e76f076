#include "ballplate/commission/servo_check.hpp"

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <set>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "two_sided.hpp"

namespace ballplate::commission {
namespace {

constexpr double kStepShaftDeg = 6.0;
// Below this the channel moved nothing: a third of the step, well above the camera's noise.
constexpr double kMovedDeg = 2.0;

// How the plate's tilt answers each horn near level: the columns of ∂(α, β)/∂γ. They point
// 120° apart, so a tilt change names the servo that made it without knowing the plate's height
// (which a miswired rig's "level" may put anywhere).
std::array<Eigen::Vector2d, 3> tiltColumns(const config::RigConfig& rig) {
    const kinematics::ServoAngles level = rig.levelServoRad();
    const kinematics::PlatePose base = kinematics::solveFk(rig.geometry, level).value();
    std::array<Eigen::Vector2d, 3> columns;
    const double nudgeRad = degToRad(1.0);
    for (int leg = 0; leg < 3; ++leg) {
        kinematics::ServoAngles nudged = level;
        nudged[leg] += nudgeRad;
        const kinematics::PlatePose pose = kinematics::solveFk(rig.geometry, nudged, &base).value();
        columns[leg] =
            Eigen::Vector2d(pose.alphaRad - base.alphaRad, pose.betaRad - base.betaRad) / nudgeRad;
    }
    return columns;
}

std::string servoName(int leg) {
    return "servo " + std::to_string(leg + 1);
}

}  // namespace

Result<ServoCheck> checkServos(PlateProbe& probe, const config::RigConfig& rig) {
    const auto level = rig.servoMap().pulsesUsFor(rig.levelServoRad());
    if (!level)
        return Result<ServoCheck>::failure("the rig file's level pose: " + level.error());
    probe.command(level.value());
    probe.planWork(4);  // the rest pose, then each servo's move and return
    const auto base = probe.still(3 * detail::kSettleS, detail::kStillFrames);
    if (!base)
        return Result<ServoCheck>::failure(base.error());
    probe.unitDone();

    const auto columns = tiltColumns(rig);
    ServoCheck check;
    for (int slot = 0; slot < 3; ++slot) {
        std::array<double, 3> pulses = level.value();
        pulses[slot] += kStepShaftDeg * rig.servos[slot].usPerDeg;
        probe.command(pulses);
        const auto moved = probe.still(detail::kSettleS, detail::kStillFrames);
        probe.command(level.value());
        const auto back = probe.still(detail::kSettleS, detail::kStillFrames);
        if (!moved || !back)
            return Result<ServoCheck>::failure(!moved ? moved.error() : back.error());
        probe.unitDone();
        // The servo whose own tilt direction explains the change, and by how much it turned.
        const Eigen::Vector2d change(moved.value().tilt.alphaRad - back.value().tilt.alphaRad,
                                     moved.value().tilt.betaRad - back.value().tilt.betaRad);
        int biggest = 0;
        double bestMiss = std::numeric_limits<double>::infinity(), turnedRad = 0.0;
        for (int leg = 0; leg < 3; ++leg) {
            const double turned = columns[leg].dot(change) / columns[leg].squaredNorm();
            const double miss = (change - turned * columns[leg]).norm();
            if (miss < bestMiss) {
                bestMiss = miss;
                biggest = leg;
                turnedRad = turned;
            }
        }
        const double turnedDeg = radToDeg(turnedRad);
        const int channel = rig.servos[slot].channel;
        if (std::abs(turnedDeg) < kMovedDeg) {
            check.findings.push_back("channel " + std::to_string(channel) +
                                     " moves no servo (unplugged, or no power to the servos?)");
            continue;
        }
        check.movedServo[slot] = biggest;
        check.movedDeg[slot] = turnedDeg;
        if (biggest != slot) {
            check.findings.push_back(servoName(biggest) + " is on channel " +
                                     std::to_string(channel) + " (the rig file puts " +
                                     servoName(slot) + " there)");
        }
        // A bigger pulse turns the shaft up; the servo's own direction says what γ does then.
        const double expectedSign = rig.servos[biggest].direction;
        check.reversed[slot] = turnedDeg * expectedSign < 0.0;
        if (check.reversed[slot])
            check.findings.push_back(servoName(biggest) + " turns the wrong way");
    }

    // A fix exists when each channel moved a different servo.
    const std::set<int> moved(check.movedServo.begin(), check.movedServo.end());
    if (!check.allRight() && !moved.count(-1) && moved.size() == 3) {
        const kinematics::ServoAngles levelRad = rig.levelServoRad();
        config::RigConfig fixed = rig;
        for (int slot = 0; slot < 3; ++slot) {
            const int leg = check.movedServo[slot];
            fixed.servos[leg].channel = rig.servos[slot].channel;
            if (check.reversed[slot]) {
                // Turn the map round the level pose, so level still commands the same pulse.
                auto& servo = fixed.servos[leg];
                servo.hornLevelDeg += 2.0 * servo.direction * radToDeg(levelRad[leg]);
                servo.direction = -servo.direction;
            }
        }
        check.fixed = fixed;
    }
    return Result<ServoCheck>::success(check);
}

}  // namespace ballplate::commission
