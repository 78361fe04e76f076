// The step an operator clicks: seen by the loop only from the click on, timed from the click.
#include <gtest/gtest.h>

#include <vector>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/tuning/clicked_step.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"

namespace ballplate::tuning {
namespace {

// The held step's schedule is read the prediction ahead, so the loop acts on its target from a
// frame before it changes; a click it can act on no earlier than the next frame, which comes up
// to a frame later, and its command as late again as with the held step. So the clicked step
// settles no sooner than the held step and at most a frame and the lead later. Timed from the
// schedule's change instead of the click, it would come out the lead (28 ms) sooner than the held
// step; the click seen at once, a frame's share sooner.
TEST(ClickedStep, SettlesNoSoonerThanTheHeldStepAndAtMostAFrameAndTheLeadLater) {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    const control::ControllerGains gains = control::defaultControllerGains();
    const twin::TwinParams twinParams;
    const std::vector<std::uint64_t> seeds = {1, 2, 3};
    double heldMeanS = 0.0;
    for (std::uint64_t seed : seeds) {
        twin::Scenario held = twin::builtinScenario("held-step");
        held.seed = seed;
        const twin::RunMetrics m =
            twin::computeMetrics(twin::runClosedLoop(rig, held, gains), held);
        ASSERT_TRUE(m.settlingS);
        heldMeanS += *m.settlingS / seeds.size();
    }
    const ClickedStep clicked = measureClickedStep(rig, twinParams, gains, seeds, 4);
    ASSERT_TRUE(clicked.meanSettlingS && clicked.typicalSettlingS && clicked.settlingS);
    const double leadS = gains.estimator.actuationDelayS;
    const double frameS = 1.0 / twinParams.cameraFps;
    EXPECT_GE(*clicked.meanSettlingS, heldMeanS);
    EXPECT_LE(*clicked.meanSettlingS, heldMeanS + leadS + frameS);
    EXPECT_LE(*clicked.typicalSettlingS, *clicked.settlingS);
    EXPECT_LE(clicked.meanOvershootPct, clicked.overshootPct);
    EXPECT_FALSE(clicked.fell);
}

// The click lands the frame phase after the hold, its schedule the lead later, and the run goes
// on as long as asked after it; unless told, the hold is the held step's 3 s.
TEST(ClickedStep, TheScheduleChangesTheLeadAfterTheClick) {
    twin::TwinParams twinParams;
    twinParams.cameraFps = 25.0;
    const twin::Scenario s = clickedStepTest(twinParams, 4, 0.5, 0.030, 2.0, 1.0);
    const twin::Scenario held = twin::builtinScenario("held-step");
    ASSERT_EQ(s.setpoints.size(), held.setpoints.size());
    EXPECT_NEAR(s.setpoints.back().timeS, 1.0 + 0.5 / 25.0 + 0.030, 1e-12);
    EXPECT_NEAR(s.durationS, s.setpoints.back().timeS + 2.0, 1e-12);
    EXPECT_EQ(s.seed, 4u);
    EXPECT_EQ(s.twin.cameraFps, 25.0);
    const twin::Scenario asHeld = clickedStepTest(twinParams, 4, 0.0, 0.0);
    EXPECT_NEAR(asHeld.setpoints.back().timeS, held.setpoints.back().timeS, 1e-12);
}

// A ball that leaves the plate settles nowhere: no settling figures, and the fall is counted.
TEST(ClickedStep, ABallDroppedLeavesNoSettlingFigures) {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    control::ControllerGains flung = control::defaultControllerGains();
    flung.x = flung.y = control::PidGains::fromOperatorUnits(40.0, 0.0, 0.0, 0.01);
    const ClickedStep clicked = measureClickedStep(rig, twin::TwinParams{}, flung, {1}, 1, 3.0);
    EXPECT_TRUE(clicked.fell);
    EXPECT_FALSE(clicked.settlingS);
    EXPECT_FALSE(clicked.meanSettlingS);
}

}  // namespace
}  // namespace ballplate::tuning
