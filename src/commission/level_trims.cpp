#include "ballplate/commission/level_trims.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "ballplate/actuation/pulse_planner.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "two_sided.hpp"

namespace ballplate::commission {
namespace {

// A correction this small is below what the camera resolves: the trims have converged.
constexpr double kConvergedDeg = 0.02;

}  // namespace

double tiltMagnitudeDeg(const kinematics::Tilt& tilt) {
    return radToDeg(kinematics::angleBetweenRad(kinematics::tiltNormal(tilt), {0, 0, 1}));
}

double pwmStepTiltDeg(const config::RigConfig& rig) {
    const double tickUs = actuation::PulsePlanner(rig).timing().tickUs();
    const kinematics::ServoMap map = rig.servoMap();
    const kinematics::ServoAngles level = rig.levelServoRad();
    const auto pulses = map.pulsesUsFor(level);
    const auto base = kinematics::solveFk(rig.geometry, level);
    if (!pulses || !base)
        return 0.0;
    double largestDeg = 0.0;
    for (int leg = 0; leg < 3; ++leg) {
        kinematics::ServoAngles stepped = level;
        stepped[leg] = map.servoRadFor(leg, pulses.value()[leg] + tickUs);
        if (const auto moved = kinematics::solveFk(rig.geometry, stepped, &base.value()))
            largestDeg = std::max(largestDeg, radToDeg(kinematics::angleBetweenRad(
                                                  moved.value().normal(), base.value().normal())));
    }
    return largestDeg;
}

Result<LevelTrims> findLevelTrims(PlateProbe& probe, const config::RigConfig& rig,
                                  int maxIterations) {
    LevelTrims out;
    out.trimmed = rig;
    out.pwmStepTiltDeg = pwmStepTiltDeg(rig);
    const kinematics::ServoAngles levelRad = rig.levelServoRad();
    if (const auto datum = detail::establishHeightDatum(probe, rig); !datum)
        return Result<LevelTrims>::failure(datum.error());
    probe.planWork(maxIterations + 1);  // at most; a level found sooner ends it sooner
    // The pulses round to PCA9685 ticks, so near level the corrections can step between two
    // tick patterns either side of level, neither within kConvergedDeg: the run stops when a
    // pattern comes back, and keeps the levellest one seen.
    struct Seen {
        config::RigConfig trimmed;
        std::array<double, 3> correctionDeg{};
        double tiltDeg = 0.0, spreadDeg = 0.0;
    };
    std::optional<Seen> levellest;
    std::vector<std::array<double, 3>> pulsesSent;
    for (int iteration = 0;; ++iteration) {
        const auto pulses = out.trimmed.servoMap().pulsesUsFor(levelRad);
        if (!pulses)
            return Result<LevelTrims>::failure("the level pose: " + pulses.error());
        const auto reading = detail::readBothSides(probe, pulses.value());
        if (!reading)
            return Result<LevelTrims>::failure(reading.error());
        probe.unitDone();
        const StillReading& seen = reading.value().mean;
        const double tiltDeg = tiltMagnitudeDeg(seen.tilt);
        if (iteration == 0) {
            out.initialTiltDeg = tiltDeg;
            for (int leg = 0; leg < 3; ++leg)
                out.playDeg[leg] = std::abs(radToDeg(reading.value().playRad[leg]));
        }
        out.residualTiltDeg = tiltDeg;
        out.spreadDeg = seen.spreadDeg;
        out.iterations = iteration;
        if (!levellest || tiltDeg < levellest->tiltDeg)
            levellest = Seen{out.trimmed, out.correctionDeg, tiltDeg, seen.spreadDeg};
        const bool cycled = std::find(pulsesSent.begin(), pulsesSent.end(),
                                      reading.value().pulsesUs) != pulsesSent.end();
        pulsesSent.push_back(reading.value().pulsesUs);
        // The horns stand at the angles the seen pose needs, not at those the rig file gives
        // the pulses really sent (rounded to the PCA9685's ticks): move each servo's idea of
        // "horn level" by the difference.
        const kinematics::ServoMap map = out.trimmed.servoMap();
        double largestDeg = 0.0;
        std::array<double, 3> errorDeg{};
        for (int leg = 0; leg < 3; ++leg) {
            const double expectedRad = map.servoRadFor(leg, reading.value().pulsesUs[leg]);
            errorDeg[leg] = radToDeg(seen.servoRad[leg] - expectedRad);
            largestDeg = std::max(largestDeg, std::abs(errorDeg[leg]));
        }
        if (largestDeg < kConvergedDeg || iteration == maxIterations || cycled)
            break;
        for (int leg = 0; leg < 3; ++leg) {
            auto& servo = out.trimmed.servos[leg];
            servo.hornLevelDeg -= servo.direction * errorDeg[leg];
            out.correctionDeg[leg] -= servo.direction * errorDeg[leg];
        }
    }
    if (levellest && levellest->tiltDeg < out.residualTiltDeg) {
        out.trimmed = levellest->trimmed;
        out.correctionDeg = levellest->correctionDeg;
        out.residualTiltDeg = levellest->tiltDeg;
        out.spreadDeg = levellest->spreadDeg;
    }
    return Result<LevelTrims>::success(out);
}

}  // namespace ballplate::commission
