#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "ballplate/common/rolling_ball.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/tuning/gain_tuner.hpp"

namespace ballplate::tuning {
namespace {

config::RigConfig shippedRig() {
    return config::loadRigConfig(config::findDataFile("calib/rig.json"));
}

// The last time the closed loop x'' = ω²(1 − x) − 2ζω·x' is outside ±5 % of 1, integrated
// step by step (RK4), independently of the closed form the design uses.
double integratedSettlingS(double zeta, double omega) {
    constexpr double dt = 1e-4;
    double x = 0.0, v = 0.0, last = 0.0;
    auto accel = [&](double px, double pv) {
        return omega * omega * (1.0 - px) - 2 * zeta * omega * pv;
    };
    for (double t = 0.0; t < 60.0 / omega; t += dt) {
        if (std::abs(x - 1.0) > 0.05)
            last = t;
        const double k1x = v, k1v = accel(x, v);
        const double k2x = v + 0.5 * dt * k1v, k2v = accel(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v);
        const double k3x = v + 0.5 * dt * k2v, k3v = accel(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v);
        const double k4x = v + dt * k3v, k4v = accel(x + dt * k3x, v + dt * k3v);
        x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    return last;
}

TEST(SecondOrderDesign, OvershootAndSettlingAgreeWithTheIntegratedLoop) {
    for (double overshoot : {1.0, 5.0, 10.0, 25.0}) {
        const double zeta = dampingRatioForOvershoot(overshoot);
        const SecondOrderDesign design = designForSettling(zeta, 1.2);
        EXPECT_NEAR(design.overshootPct(), overshoot, 1e-9);
        EXPECT_NEAR(design.settlingS(), 1.2, 1e-9);
        // One integration step of 0.1 ms and the design's own 1 ms grid bound the difference.
        EXPECT_NEAR(integratedSettlingS(zeta, design.naturalFrequencyRadPerS), 1.2, 0.002)
            << "overshoot " << overshoot;
    }
    EXPECT_DOUBLE_EQ(dampingRatioForOvershoot(0.0), 1.0);
    // The textbook value: 5 % overshoot is ζ ≈ 0.690.
    EXPECT_NEAR(dampingRatioForOvershoot(5.0), 0.690, 0.001);
}

TEST(SecondOrderDesign, GainsPlaceThePolesOfTheDoubleIntegrator) {
    const SecondOrderDesign design{0.8, 4.0};
    const control::PidGains g = design.gains(kRollingAccelerationMps2, 0.01);
    // s² + b·Kd·s + b·Kp must be s² + 2ζω·s + ω².
    EXPECT_NEAR(kRollingAccelerationMps2 * g.kpRadPerM, 16.0, 1e-9);
    EXPECT_NEAR(kRollingAccelerationMps2 * g.kdRadSPerM, 6.4, 1e-9);
    EXPECT_EQ(g.kiRadPerMS, 0.0);
}

TEST(Tuning, TheDefaultTwinGetsTheSettlingAndOvershootAsked) {
    TuneRequest request;
    request.settlingS = 1.2;
    request.overshootPct = 5.0;
    const TuneResult result = tuneController(shippedRig(), twin::TwinParams{}, request);
    ASSERT_TRUE(result.met) << result.refusal;
    for (const Performance* p : {&result.predicted, &result.measured}) {
        ASSERT_TRUE(p->stepSettlingS);
        EXPECT_NEAR(*p->stepSettlingS, 1.2, 0.2 * 1.2);
        EXPECT_LE(p->stepOvershootPct.value_or(0.0), 5.0 + 3.0);
        EXPECT_FALSE(p->fell);
    }
    std::cout << "default twin, asked 1.2 s / 5 %: settles " << *result.measured.stepSettlingS
              << " s, overshoot " << result.measured.stepOvershootPct.value_or(0.0) << " %\n";
}

TEST(Tuning, AFasterRequestThanTheRigCanMeetIsRefusedWithTheFastestFigures) {
    TuneRequest request;
    request.settlingS = 0.3;
    const TuneResult result = tuneController(shippedRig(), twin::TwinParams{}, request);
    EXPECT_FALSE(result.met);
    EXPECT_NE(result.refusal.find("fastest the twin reached"), std::string::npos) << result.refusal;
    ASSERT_TRUE(result.chosen.performance.stepSettlingS);
    EXPECT_GT(*result.chosen.performance.stepSettlingS, 1.2 * 0.3);
    EXPECT_LE(result.chosen.performance.stepOvershootPct.value_or(0.0), 5.0);
}

struct OtherTwin {
    const char* name;
    twin::TwinParams params;
};

std::vector<OtherTwin> otherTwins() {
    twin::TwinParams slowCamera, slowServos, fastCamera;
    slowCamera.cameraLatencyS = 0.150;
    slowCamera.cameraFps = 15.0;
    slowServos.servoSpeedDegPerS = 200.0;
    slowServos.servoBacklashDeg = 1.5;
    fastCamera.cameraFps = 60.0;
    fastCamera.cameraLatencyS = 0.020;
    return {{"150 ms, 15 fps", slowCamera},
            {"200 deg/s, 1.5 deg play", slowServos},
            {"60 fps, 20 ms", fastCamera}};
}

// The hold's RMS over many seeds the search never saw: one seed's figure scatters by about 8 %,
// so six seeds cannot tell apart two designs that hold within a few per cent of each other
// (at 60 fps the defaults already hold about as well as the ball's noise allows).
double holdOverManySeeds(const config::RigConfig& rig, const twin::TwinParams& twin,
                         const control::ControllerGains& gains) {
    std::vector<std::uint64_t> seeds;
    for (std::uint64_t seed = 101; seed <= 124; ++seed)
        seeds.push_back(seed);
    return measureOverSeeds(rig, twin, gains, seeds, {false, false, true}).holdRmsMm.value();
}

// Gains tuned from another twin's parameters beat the defaults there on the step and the push,
// and on the hold where the defaults leave room, on noise the search never saw, and never let
// the ball fall.
TEST(Tuning, GainsTunedForAnotherTwinBeatTheDefaultsThereAndNeverDropTheBall) {
    const config::RigConfig rig = shippedRig();
    for (const auto& other : otherTwins()) {
        const TuneResult result = tuneController(rig, other.params, TuneRequest{});
        ASSERT_TRUE(result.met) << other.name << ": " << result.refusal;
        const Performance& tuned = result.measured;
        const Performance& defaults = result.currentMeasured;
        EXPECT_FALSE(tuned.fell) << other.name;
        ASSERT_TRUE(tuned.stepSettlingS && tuned.pushSettlingS && tuned.holdRmsMm) << other.name;
        ASSERT_TRUE(defaults.stepSettlingS && defaults.pushSettlingS && defaults.holdRmsMm);
        EXPECT_LT(*tuned.stepSettlingS, *defaults.stepSettlingS) << other.name;
        EXPECT_LT(*tuned.pushSettlingS, *defaults.pushSettlingS) << other.name;
        const double tunedHold = holdOverManySeeds(rig, other.params, result.chosen.gains);
        const double defaultHold = holdOverManySeeds(rig, other.params, TuneRequest{}.current);
        EXPECT_LE(tuned.stepOvershootPct.value_or(0.0), 5.0 + 3.0) << other.name;
        const std::vector<std::string> holdOnly = {"hold"};
        if (other.params.cameraFps > 30.0) {
            // At 60 fps the defaults hold about as well as the ball's noise allows, and no faster
            // design of the family holds as well: the tuner must say so, and cost little there
            // (measured 0.38 against 0.33 mm, with the step 0.72 s against 1.12 s).
            EXPECT_LE(tunedHold, 1.2 * defaultHold) << other.name;
            EXPECT_TRUE(tunedHold < defaultHold || result.notBetterOn == holdOnly) << other.name;
        } else {
            EXPECT_LT(tunedHold, defaultHold) << other.name;
            EXPECT_TRUE(result.notBetterOn.empty()) << other.name;
        }
        std::cout << other.name << ": step " << *tuned.stepSettlingS << " vs "
                  << *defaults.stepSettlingS << " s, push " << *tuned.pushSettlingS << " vs "
                  << *defaults.pushSettlingS << " s, hold " << *tuned.holdRmsMm << " vs "
                  << *defaults.holdRmsMm << " mm (" << tunedHold << " vs " << defaultHold
                  << " over 24 seeds)\n";
    }
}

TEST(Tuning, ProgressRunsToTheEndAndCanCancel) {
    TuneRequest request;
    request.settlingS = 1.5;
    double last = 0.0;
    bool monotonic = true;
    tuneController(shippedRig(), twin::TwinParams{}, request, [&](double f) {
        monotonic = monotonic && f >= last;
        last = f;
        return true;
    });
    EXPECT_TRUE(monotonic);
    EXPECT_DOUBLE_EQ(last, 1.0);
    int calls = 0;
    EXPECT_THROW(tuneController(shippedRig(), twin::TwinParams{}, request,
                                [&](double) { return ++calls < 3; }),
                 TuneCancelled);
}

TEST(Tuning, BadRequestsAreRefusedBeforeAnyRun) {
    TuneRequest request;
    request.settlingS = 0.05;
    EXPECT_THROW(tuneController(shippedRig(), twin::TwinParams{}, request), std::invalid_argument);
    request = {};
    request.overshootPct = -1.0;
    EXPECT_NE(request.validate(), "");
    request.overshootPct = std::nan("");
    EXPECT_NE(request.validate(), "");
}

TEST(TwinFile, RoundTripsAndNamesWhatIsWrong) {
    twin::TwinParams p;
    p.cameraFps = 15.0;
    p.servoTrimErrorDeg = {1.5, -1.0, 0.8};
    const twin::TwinParams back = twin::parseTwinParams(twin::twinParamsJson(p), "file.json");
    EXPECT_EQ(back.cameraFps, 15.0);
    EXPECT_EQ(back.servoTrimErrorDeg[1], -1.0);
    EXPECT_EQ(back.servoSpeedDegPerS, p.servoSpeedDegPerS);
    auto problemOf = [](const char* text) {
        try {
            twin::parseTwinParams(config::parseJsonText(text, "twin.json"), "twin.json");
        } catch (const config::ConfigError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(problemOf(R"({"schema_version": 1, "twin": {"camera_fsp": 15}})").find("camera_fsp"),
              std::string::npos);
    EXPECT_NE(problemOf(R"({"twin": {}})").find("schema_version"), std::string::npos);
    EXPECT_NE(problemOf(R"({"schema_version": 1, "twin": {"camera_fps": -3}})").find("camera_fps"),
              std::string::npos);
    EXPECT_NE(problemOf(R"({"schema_version": 1})").find("twin"), std::string::npos);
}

TEST(ControllerGains, ThePredictionDelayIsChecked) {
    control::ControllerGains g = control::defaultControllerGains();
    EXPECT_EQ(g.validate(), "");
    g.estimator.actuationDelayS = 0.6;
    EXPECT_NE(g.validate(), "");
    g.estimator.actuationDelayS = 0.03;
    g.estimator.accelerationNoiseMps2 = std::nan("");
    EXPECT_NE(g.validate(), "");
}

}  // namespace
}  // namespace ballplate::tuning
