// Speed of the per-tick maths, side by side in one run:
//   build/bench/kinematics_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
// Target (foundation issue): exact IK under 5 µs median per solve on the CI machine.
#include <benchmark/benchmark.h>

#include <vector>

#include "ballplate/actuation/pulse_planner.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/kinematics/forward_kinematics.hpp"
#include "ballplate/kinematics/inverse_kinematics.hpp"
#include "ballplate/twin/closed_loop.hpp"

namespace {

using namespace ballplate;

const config::RigConfig& rig() {
    static const config::RigConfig config =
        config::loadRigConfig(config::findDataFile("calib/rig.json"));
    return config;
}

// A spread of tilts across the working range, cycled so no single pose is cached.
const std::vector<kinematics::Tilt>& tilts() {
    static const std::vector<kinematics::Tilt> list = [] {
        std::vector<kinematics::Tilt> v;
        for (double a = -15.0; a <= 15.0; a += 2.5) {
            for (double b = -15.0; b <= 15.0; b += 2.5)
                v.push_back({degToRad(a), degToRad(b)});
        }
        return v;
    }();
    return list;
}

void ExactIk(benchmark::State& state) {
    std::size_t i = 0;
    for (auto _ : state) {
        auto ik = kinematics::solveExactIk(rig().geometry, tilts()[i++ % tilts().size()], 0.10);
        benchmark::DoNotOptimize(ik);
    }
}
BENCHMARK(ExactIk);

void ThesisIk(benchmark::State& state) {
    std::size_t i = 0;
    for (auto _ : state) {
        auto ik = kinematics::solveThesisIk(rig().geometry, tilts()[i++ % tilts().size()], 0.10);
        benchmark::DoNotOptimize(ik);
    }
}
BENCHMARK(ThesisIk);

void ForwardKinematicsWarmStart(benchmark::State& state) {
    std::vector<kinematics::IkSolution> solutions;
    for (const auto& t : tilts())
        solutions.push_back(kinematics::solveExactIk(rig().geometry, t, 0.10).value());
    std::size_t i = 0;
    for (auto _ : state) {
        const auto& s = solutions[i++ % solutions.size()];
        auto fk = kinematics::solveFk(rig().geometry, s.servoRad, &s.pose);
        benchmark::DoNotOptimize(fk);
    }
}
BENCHMARK(ForwardKinematicsWarmStart);

void ReachableClampAndPlan(benchmark::State& state) {
    const kinematics::ReachableTilt reach = rig().reachableTilt();
    actuation::PulsePlanner planner(rig());
    std::size_t i = 0;
    for (auto _ : state) {
        const kinematics::Tilt t = reach.clamp(tilts()[i++ % tilts().size()]);
        auto plan = planner.plan(reach.solve(t).value());
        benchmark::DoNotOptimize(plan);
    }
}
BENCHMARK(ReachableClampAndPlan);

// One simulated second of the whole closed loop (30 control ticks, 2000 physics steps).
void TwinClosedLoopSecond(benchmark::State& state) {
    twin::Scenario scenario = twin::builtinScenario("push");
    scenario.durationS = 1.0;
    for (auto _ : state) {
        auto run = twin::runClosedLoop(rig(), scenario, control::defaultControllerGains());
        benchmark::DoNotOptimize(run);
    }
}
BENCHMARK(TwinClosedLoopSecond)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
