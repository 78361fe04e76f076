#include "ballplate/actuation/pulse_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"

namespace ballplate::actuation {
namespace {

// Height matters little to the ball; this weight only breaks ties toward the commanded height
// (1 mm of height counts like 0.001° of tilt).
constexpr double kHeightWeightRadPerM = 0.02;

double halfPlayRad(const kinematics::ServoCalibration& servo) {
    return 0.5 * degToRad(servo.backlashDeg);
}

double halfDeadBandRad(const kinematics::ServoCalibration& servo) {
    return 0.5 * degToRad(servo.deadBandUs / servo.usPerDeg);
}

}  // namespace

PulsePlanner::PulsePlanner(const config::RigConfig& rig)
    : geometry_(rig.geometry),
      servos_(rig.servoMap()),
      timing_(rig.pwmFrequencyHz, rig.pca9685OscillatorHz) {}

PulsePlanner::ServoBelief PulsePlanner::predict(int leg, const ServoBelief& belief,
                                                double pulseUs) const {
    const auto& servo = servos_.calibration(leg);
    const double target = servos_.servoRadFor(leg, pulseUs - trimUs_[leg]);
    if (!known_)
        return {target, target};  // at rest there, horn centred in its play
    ServoBelief next = belief;
    const double error = target - belief.motorRad;
    if (std::abs(error) > halfDeadBandRad(servo)) {
        next.motorRad = target - std::copysign(halfDeadBandRad(servo), error);
    }
    next.hornRad = std::clamp(belief.hornRad, next.motorRad - halfPlayRad(servo),
                              next.motorRad + halfPlayRad(servo));
    return next;
}

Result<PulsePlan> PulsePlanner::plan(const kinematics::IkSolution& solution) {
    const auto inRange = servos_.pulsesUsFor(solution.servoRad);
    if (!inRange)
        return Result<PulsePlan>::failure(inRange.error());

    // The motor position that pushes each horn to the wanted angle, and the ticks around it.
    std::array<std::array<double, 2>, 3> options{};
    for (int leg = 0; leg < 3; ++leg) {
        const auto& servo = servos_.calibration(leg);
        const double want = solution.servoRad[leg];
        const double horn = belief_[leg].hornRad;
        const double lead = halfPlayRad(servo) + halfDeadBandRad(servo);
        double motorTarget = want;
        if (known_ && want > horn)
            motorTarget = want + lead;
        if (known_ && want < horn)
            motorTarget = want - lead;
        const auto pulse = servos_.pulseUsFor(leg, motorTarget);
        const double exactTicks =
            ((pulse ? pulse.value() : inRange.value()[leg]) + trimUs_[leg]) / timing_.tickUs();
        options[leg] = {std::floor(exactTicks) * timing_.tickUs(),
                        std::ceil(exactTicks) * timing_.tickUs()};
    }

    PulsePlan best;
    std::array<ServoBelief, 3> bestBelief{};
    double bestCost = std::numeric_limits<double>::infinity();
    for (int combination = 0; combination < 8; ++combination) {
        PulsePlan candidate;
        std::array<ServoBelief, 3> belief{};
        kinematics::ServoAngles horns{};
        bool inPulseRange = true;
        for (int leg = 0; leg < 3; ++leg) {
            candidate.pulsesUs[leg] = options[leg][(combination >> leg) & 1];
            candidate.ticks[leg] =
                static_cast<int>(std::lround(candidate.pulsesUs[leg] / timing_.tickUs()));
            const auto& servo = servos_.calibration(leg);
            inPulseRange = inPulseRange && candidate.pulsesUs[leg] >= servo.pulseMinUs &&
                           candidate.pulsesUs[leg] <= servo.pulseMaxUs;
            belief[leg] = predict(leg, belief_[leg], candidate.pulsesUs[leg]);
            horns[leg] = belief[leg].hornRad;
        }
        if (!inPulseRange)
            continue;
        const auto pose = kinematics::solveFk(geometry_, horns, &solution.pose);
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
            bestBelief = belief;
        }
    }
    if (!std::isfinite(bestCost)) {
        return Result<PulsePlan>::failure(
            "no tick combination stays inside the pulse range (with the trims)");
    }
    belief_ = bestBelief;
    known_ = true;
    return Result<PulsePlan>::success(best);
}

}  // namespace ballplate::actuation
