#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "ballplate/common/units.hpp"
#include "ballplate/control/pid_axis.hpp"

namespace ballplate::control {
namespace {

constexpr double kRolling = 0.6 * kGravityMps2;  // linear plant p'' = (3/5)·g·θ
constexpr double kNoLimit = 1.0;                 // rad; never reached in these tests

PidGains gains(double kp, double ki, double kd, double filterS = 0.0) {
    return {kp, ki, kd, filterS};
}

TEST(PidGains, OperatorUnitsConvertToSi) {
    // 1 deg/cm = (π/180) rad per 0.01 m.
    const PidGains g = PidGains::fromOperatorUnits(0.32, 0.09, 0.40, 0.0);
    EXPECT_NEAR(g.kpRadPerM, 0.32 * kPi / 180.0 / 0.01, 1e-12);
    EXPECT_NEAR(g.kiRadPerMS, 0.09 * kPi / 180.0 / 0.01, 1e-12);
    EXPECT_NEAR(g.kdRadSPerM, 0.40 * kPi / 180.0 / 0.01, 1e-12);
    EXPECT_NEAR(g.kpDegPerCm(), 0.32, 1e-12);
    EXPECT_NEAR(g.kiDegPerCmS(), 0.09, 1e-12);
    EXPECT_NEAR(g.kdDegSPerCm(), 0.40, 1e-12);
}

TEST(PidGains, ValidateRejectsNegativeNaNAndBadFilter) {
    EXPECT_EQ(gains(1, 0.1, 0.5).validate(), "");
    EXPECT_NE(gains(-1, 0, 0).validate().find("Kp"), std::string::npos);
    EXPECT_NE(gains(1, std::nan(""), 0).validate().find("Ki"), std::string::npos);
    EXPECT_NE(gains(1, 0, 0, 2.0).validate().find("filter"), std::string::npos);
    EXPECT_THROW(PidAxis(gains(-1, 0, 0)), std::invalid_argument);
}

// The PID on the linearised plant G(s) = 0.6·g/s² against the exact closed-loop solution
// x(t) = exp(A·t)·x0 with state (p, v, ∫p): sampling at 1 kHz should change it by well under
// a millimetre over a 10 cm step.
TEST(PidAxis, StepOnLinearPlantFollowsTheAnalyticResponse) {
    const double kp = 2.0, ki = 0.5, kd = 1.0;
    PidAxis pid(gains(kp, ki, kd));
    const double dt = 0.001;
    double p = 0.10, v = 0.0;

    Eigen::Matrix3d a;
    a << 0, 1, 0, -kRolling * kp, -kRolling * kd, -kRolling * ki, 1, 0, 0;
    const Eigen::Vector3d x0(0.10, 0.0, 0.0);
    double worst = 0.0;
    for (int k = 0; k < 5000; ++k) {
        const double u = pid.update(0.0, 0.0, p, dt, kNoLimit);
        const double acc = kRolling * u;
        p += v * dt + 0.5 * acc * dt * dt;
        v += acc * dt;
        const Eigen::Vector3d exact = (a * ((k + 1) * dt)).exp() * x0;
        worst = std::max(worst, std::abs(p - exact[0]));
    }
    EXPECT_LT(worst, 0.0005);
    EXPECT_LT(std::abs(p), 0.01);  // the step really happened (slow integral mode remains)
}

TEST(PidAxis, SetpointStepMovesOnlyTheProportionalTerm) {
    PidAxis pid(gains(2.0, 0.0, 1.0));
    pid.update(0.0, 0.0, 0.01, 0.033, kNoLimit);
    const double before = pid.update(0.0, 0.0, 0.01, 0.033, kNoLimit);
    const double after = pid.update(0.05, 0.0, 0.01, 0.033, kNoLimit);
    EXPECT_NEAR(after - before, 2.0 * 0.05, 1e-12);  // no derivative kick
}

TEST(PidAxis, AntiWindupKeepsTheIntegralOutOfSaturation) {
    const double limit = 0.1;
    PidAxis pid(gains(1.0, 1.0, 0.0));
    for (int k = 0; k < 1000; ++k)
        pid.update(1.0, 0.0, 0.0, 0.01, limit);  // 10 s saturated
    // A plain integrator would hold 10 rad here; conditional integration held it at nothing.
    EXPECT_LE(std::abs(pid.integralTerm()), limit);
    // So when the error reverses the output follows at once, without unwinding.
    const double before = pid.integralTerm();
    const double out = pid.update(-0.05, 0.0, 0.0, 0.01, limit);
    EXPECT_NEAR(out, -0.05 + before - 0.05 * 0.01, 1e-12);
    EXPECT_LT(out, 0.0);
}

TEST(PidAxis, IntegralStillWorksBelowTheLimit) {
    const double limit = 0.1;
    PidAxis pid(gains(1.0, 1.0, 0.0));
    double out = 0.0;
    for (int k = 0; k < 1000; ++k)
        out = pid.update(0.01, 0.0, 0.0, 0.01, limit);
    // The integral grows until P + I reaches the limit, and stops within one step of it.
    EXPECT_NEAR(out, limit, 1e-4 + 1e-12);
    EXPECT_NEAR(pid.integralTerm(), limit - 0.01, 2e-4);  // within one step of 1e-4
}

TEST(PidAxis, AppliedBelowOutputUndoesThatStepsIntegration) {
    PidAxis pid(gains(0.0, 1.0, 0.0));
    pid.update(0.0, 0.0, 0.0, 0.01, kNoLimit);
    pid.update(1.0, 0.0, 0.0, 0.01, kNoLimit);
    const double integral = pid.integralTerm();
    pid.update(1.0, 0.0, 0.0, 0.01, kNoLimit);
    pid.applied(0.0);  // another limit cut the output: this step must not wind up
    EXPECT_NEAR(pid.integralTerm(), integral, 1e-12);
}

TEST(PidAxis, StartFromIsBumplessThenHandsOverToNormalControl) {
    PidAxis pid(gains(2.0, 0.5, 0.0));
    pid.startFrom(0.0, 0.03, 0.07);
    const double first = pid.update(0.0, 0.0, 0.03, 0.033, kNoLimit);
    // The first output is the current one plus this step's integration only.
    EXPECT_NEAR(first, 0.07 + 0.5 * (-0.03) * 0.033, 1e-12);
    double out = first;
    for (int k = 0; k < 60; ++k)
        out = pid.update(0.0, 0.0, 0.03, 0.033, kNoLimit);
    // Two seconds later (8 fade time constants) it is P + I alone, the offset gone.
    EXPECT_NEAR(out, 2.0 * -0.03 + pid.integralTerm(), 0.0005 * 0.13);
}

TEST(PidAxis, GainChangeDoesNotJumpTheOutput) {
    PidAxis pid(gains(2.0, 0.5, 0.0));
    pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    double out = 0.0;
    for (int k = 0; k < 30; ++k)
        out = pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    pid.setGains(gains(2.0, 5.0, 0.0));
    const double next = pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    EXPECT_NEAR(next - out, 5.0 * (-0.02) * 0.033, 1e-12);
}

// A new Kp or Kd would change the output at once for the same error; the difference fades
// instead (over kTransferFadeS), so the plate does not jump when the operator tunes.
TEST(PidAxis, ProportionalAndDerivativeGainChangesAreBumplessToo) {
    PidAxis pid(gains(2.0, 0.0, 0.3));
    double out = 0.0;
    for (int k = 0; k < 30; ++k)
        out = pid.update(0.0, 0.0, 0.02 + 0.001 * k, 0.033, kNoLimit);
    pid.setGains(gains(4.0, 0.0, 0.9));
    // The same measurement again (no new rate): what the next step adds is only the fading.
    const double next = pid.update(0.0, 0.0, 0.02 + 0.001 * 30, 0.033, kNoLimit);
    EXPECT_NEAR(next, out, 0.01 * std::abs(out) + 0.004);
    // And the difference is gone two seconds later (eight fade times): the new gains rule.
    double later = 0.0;
    for (int k = 0; k < 60; ++k)
        later = pid.update(0.0, 0.0, 0.05, 0.033, kNoLimit);
    EXPECT_NEAR(later, -4.0 * 0.05, 1e-3);
}

// Ki set to 0 does not drop the integral at once: it fades out like any other change.
TEST(PidAxis, SettingKiToZeroDoesNotDropTheIntegral) {
    PidAxis pid(gains(1.0, 2.0, 0.0));
    double out = 0.0;
    for (int k = 0; k < 60; ++k)
        out = pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    ASSERT_LT(pid.integralTerm(), -0.01);
    pid.setGains(gains(1.0, 0.0, 0.0));
    const double next = pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    EXPECT_NEAR(next, out, 0.2 * std::abs(out - (-0.02)));  // within the first fade step
    EXPECT_DOUBLE_EQ(pid.integralTerm(), 0.0);
}

TEST(PidAxis, IntegratorFreezesWhileTheBallIsNotSeen) {
    PidAxis pid(gains(2.0, 0.5, 1.0));
    pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    for (int k = 0; k < 10; ++k)
        pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    const double integral = pid.integralTerm();
    for (int k = 0; k < 50; ++k)
        EXPECT_DOUBLE_EQ(pid.updateWithoutMeasurement(kNoLimit), integral);
    EXPECT_DOUBLE_EQ(pid.integralTerm(), integral);
    // Seen again far away: no derivative kick from the jump, no integration on the restart.
    const double out = pid.update(0.0, 0.0, -0.05, 0.033, kNoLimit);
    EXPECT_NEAR(out, 2.0 * 0.05 + integral, 1e-12);
}

TEST(PidAxis, UnusableTimeStepKeepsTheLastOutput) {
    PidAxis pid(gains(2.0, 0.5, 1.0));
    pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    const double out = pid.update(0.0, 0.0, 0.02, 0.033, kNoLimit);
    EXPECT_DOUBLE_EQ(pid.update(0.0, 0.0, 0.01, 0.0, kNoLimit), out);
    EXPECT_DOUBLE_EQ(pid.update(0.0, 0.0, 0.01, std::nan(""), kNoLimit), out);
    EXPECT_DOUBLE_EQ(pid.update(0.0, 0.0, std::nan(""), 0.033, kNoLimit), out);
}

TEST(PidAxis, DerivativeFilterSmoothsARateStep) {
    PidAxis raw(gains(0.0, 0.0, 1.0, 0.0));
    PidAxis filtered(gains(0.0, 0.0, 1.0, 0.1));
    raw.update(0.0, 0.0, 0.0, 0.01, kNoLimit);
    filtered.update(0.0, 0.0, 0.0, 0.01, kNoLimit);
    // The ball starts moving at 1 m/s: the filtered derivative gets dt/(τ+dt) of it at first.
    EXPECT_NEAR(raw.update(0.0, 0.0, 0.01, 0.01, kNoLimit), -1.0, 1e-12);
    EXPECT_NEAR(filtered.update(0.0, 0.0, 0.01, 0.01, kNoLimit), -1.0 * 0.01 / 0.11, 1e-12);
}

}  // namespace
}  // namespace ballplate::control
