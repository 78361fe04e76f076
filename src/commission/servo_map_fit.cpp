#include "ballplate/commission/servo_map_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ballplate/common/units.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "ballplate/kinematics/reachable_tilt.hpp"
#include "two_sided.hpp"

namespace ballplate::commission {
namespace {

constexpr double kHeightStepM = 0.006;
constexpr int kMinPoses = 6;

struct Pose {
    kinematics::Tilt tilt;
    double heightM;
};

std::vector<Pose> sweepPoses(const config::RigConfig& rig, double sweepDeg, int side) {
    std::vector<Pose> poses;
    const double neutral = rig.geometry.neutralHeightM;
    for (int i = 0; i < side; ++i) {
        for (int j = 0; j < side; ++j) {
            const double a = side == 1 ? 0.0 : -sweepDeg + 2.0 * sweepDeg * i / (side - 1);
            const double b = side == 1 ? 0.0 : -sweepDeg + 2.0 * sweepDeg * j / (side - 1);
            poses.push_back({{degToRad(a), degToRad(b)}, neutral});
        }
    }
    poses.push_back({{}, neutral + kHeightStepM});
    poses.push_back({{}, neutral - kHeightStepM});
    return poses;
}

double rms(const std::vector<double>& values) {
    double sum = 0.0;
    for (double v : values)
        sum += v * v;
    return values.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(values.size()));
}

}  // namespace

double backlashFromPlayDeg(double playDeg, const kinematics::ServoCalibration& servo) {
    return std::clamp(playDeg - servo.deadBandUs / servo.usPerDeg, 0.0, 5.0);
}

config::RigConfig withBacklashOf(const config::RigConfig& rig, const twin::TwinParams& twin) {
    config::RigConfig file = rig;
    for (auto& servo : file.servos)
        servo.backlashDeg = backlashFromPlayDeg(
            twin.servoBacklashDeg + twin.servoDeadBandUs / servo.usPerDeg, servo);
    return file;
}

Result<ServoMapFit> fitServoMaps(PlateProbe& probe, const config::RigConfig& rig, double sweepDeg,
                                 int side) {
    std::array<std::vector<double>, 3> anglesDeg, pulses;
    std::array<double, 3> playSum{};
    ServoMapFit out;
    if (const auto datum = detail::ensureHeightDatum(probe, rig); !datum)
        return Result<ServoMapFit>::failure(datum.error());
    const std::vector<Pose> poses = sweepPoses(rig, sweepDeg, side);
    probe.planWork(static_cast<int>(poses.size()));
    for (const Pose& pose : poses) {
        // Counted as each pose ends, read or skipped as out of reach.
        struct Counted {
            PlateProbe& probe;
            ~Counted() { probe.unitDone(); }
        } counted{probe};
        // Through the reachable set at the pose's height: the rig's tilt limit holds here too.
        const kinematics::ReachableTilt reach(rig.geometry, rig.servoMap(), rig.tiltLimitRad,
                                              pose.heightM);
        const auto ik = reach.solve(pose.tilt);
        if (!ik)
            continue;
        const auto command = rig.servoMap().pulsesUsFor(ik.value().servoRad);
        if (!command)
            continue;  // outside this rig's pulse range: the grid is only a suggestion
        const auto reading = detail::readBothSides(probe, command.value());
        if (!reading)
            return Result<ServoMapFit>::failure(reading.error());
        for (int leg = 0; leg < 3; ++leg) {
            anglesDeg[leg].push_back(radToDeg(reading.value().mean.servoRad[leg]));
            pulses[leg].push_back(reading.value().pulsesUs[leg]);
            playSum[leg] += std::abs(radToDeg(reading.value().playRad[leg]));
        }
        ++out.poses;
    }
    if (out.poses < kMinPoses) {
        return Result<ServoMapFit>::failure("only " + std::to_string(out.poses) +
                                            " poses of the sweep could be reached; need " +
                                            std::to_string(kMinPoses));
    }
    out.fitted = rig;
    for (int leg = 0; leg < 3; ++leg) {
        const int n = out.poses;
        Eigen::MatrixXd a(n, 2);
        Eigen::VectorXd b(n);
        for (int k = 0; k < n; ++k) {
            a(k, 0) = 1.0;
            a(k, 1) = anglesDeg[leg][k];
            b(k) = pulses[leg][k];
        }
        const Eigen::Vector2d fit = a.colPivHouseholderQr().solve(b);
        const auto& old = rig.servos[leg];
        std::vector<double> before, after;
        for (int k = 0; k < n; ++k) {
            const double oldPulse =
                old.pulseAtZeroDegUs + old.usPerDeg * (old.hornLevelDeg + old.direction * a(k, 1));
            before.push_back(b(k) - oldPulse);
            after.push_back(b(k) - (fit[0] + fit[1] * a(k, 1)));
        }
        out.levelPulseUs[leg] = fit[0];
        out.usPerDeg[leg] = fit[1];
        out.residualBeforeUs[leg] = rms(before);
        out.residualAfterUs[leg] = rms(after);
        out.playDeg[leg] = playSum[leg] / n;
        // pulse = zero-pulse + usPerDeg·(horn level + direction·γ), the zero pulse kept.
        auto& servo = out.fitted.servos[leg];
        servo.usPerDeg = std::abs(fit[1]);
        servo.direction = fit[1] >= 0.0 ? 1 : -1;
        servo.hornLevelDeg = (fit[0] - servo.pulseAtZeroDegUs) / servo.usPerDeg;
        // The pulse planner leads every reversal by half the play it believes in: with the
        // shipped 0.5° on a rig with 2° the plate lags each reversal, and the bench's drawn rigs
        // hold their ball at 1.21 mm RMS instead of 0.79 (docs/tuning.md).
        servo.backlashDeg = backlashFromPlayDeg(out.playDeg[leg], servo);
    }
    return Result<ServoMapFit>::success(out);
}

}  // namespace ballplate::commission
