#include "ballplate/actuation/pulse_planner.hpp"

#include <cmath>
#include <limits>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"

namespace ballplate::actuation {
namespace {

// Height matters little to the ball; this weight only breaks ties toward the commanded height
// (1 mm of height counts like 0.001° of tilt).
constexpr double kHeightWeightRadPerM = 0.02;
// A change of the wanted horn angle smaller than this does not count as a reversal.
constexpr double kReversalRad = 1e-6;

}  // namespace

PulsePlanner::PulsePlanner(const config::RigConfig& rig)
    : geometry_(rig.geometry),
      servos_(rig.servoMap()),
      timing_(rig.pwmFrequencyHz, rig.pca9685OscillatorHz) {}

Result<PulsePlan> PulsePlanner::plan(const kinematics::IkSolution& solution) {
    const auto inRange = servos_.pulsesUsFor(solution.servoRad);
    if (!inRange)
        return Result<PulsePlan>::failure(inRange.error());

    // Which flank of the play each horn will rest on, and so where the motor must go.
    std::array<double, 3> halfPlayRad{};
    kinematics::ServoAngles motorRad = solution.servoRad;
    for (int leg = 0; leg < 3; ++leg) {
        if (haveLast_) {
            const double change = solution.servoRad[leg] - lastWantedRad_[leg];
            if (change > kReversalRad)
                side_[leg] = 1;
            if (change < -kReversalRad)
                side_[leg] = -1;
        }
        halfPlayRad[leg] = 0.5 * degToRad(servos_.calibration(leg).backlashDeg);
        motorRad[leg] += side_[leg] * halfPlayRad[leg];
    }
    lastWantedRad_ = solution.servoRad;
    haveLast_ = true;
    const auto ideal = servos_.pulsesUsFor(motorRad);
    if (!ideal)
        return Result<PulsePlan>::failure(ideal.error());

    PulsePlan best;
    double bestCost = std::numeric_limits<double>::infinity();
    for (int combination = 0; combination < 8; ++combination) {
        PulsePlan candidate;
        kinematics::ServoAngles angles{};
        bool inRange = true;
        for (int leg = 0; leg < 3; ++leg) {
            const double exactTicks = ideal.value()[leg] / timing_.tickUs();
            const bool up = (combination >> leg) & 1;
            candidate.ticks[leg] =
                static_cast<int>(up ? std::ceil(exactTicks) : std::floor(exactTicks));
            candidate.pulsesUs[leg] = candidate.ticks[leg] * timing_.tickUs();
            const auto& servo = servos_.calibration(leg);
            inRange = inRange && candidate.pulsesUs[leg] >= servo.pulseMinUs &&
                      candidate.pulsesUs[leg] <= servo.pulseMaxUs;
            angles[leg] =
                servos_.servoRadFor(leg, candidate.pulsesUs[leg]) - side_[leg] * halfPlayRad[leg];
        }
        if (!inRange)
            continue;
        const auto pose = kinematics::solveFk(geometry_, angles, &solution.pose);
        if (!pose)
            continue;
        candidate.expectedTilt = {pose.value().alphaRad, pose.value().betaRad};
        const double cost =
            std::hypot(pose.value().alphaRad - solution.pose.alphaRad,
                       pose.value().betaRad - solution.pose.betaRad) +
            kHeightWeightRadPerM * std::abs(pose.value().heightM - solution.pose.heightM);
        if (cost < bestCost) {
            bestCost = cost;
            best = candidate;
        }
    }
    if (!std::isfinite(bestCost)) {
        return Result<PulsePlan>::failure("no tick combination stays inside the pulse range");
    }
    return Result<PulsePlan>::success(best);
}

}  // namespace ballplate::actuation
