// Planned moves beside plain steps, paths, a sequence, a twin with worse parts and the rendered
// camera, in one run: `build/bench/motion_bench`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "../worse_parts.hpp"
#include "ballplate/commission/commissioning.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/tuning/clicked_step.hpp"
#include "ballplate/tuning/gain_tuner.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "ballplate/twin/metrics.hpp"
#include "ballplate/twin/twin_population.hpp"
#include "bench_figures.hpp"
#include "fastest_step.hpp"

using namespace ballplate;

namespace {

struct HoldFigure {
    double meanMm = 0.0;
    double lowMm = 1e9;
    double highMm = 0.0;
};

twin::Scenario step(bool planned, bool held = false) {
    twin::Scenario s = twin::builtinScenario(held ? "held-step" : "step");
    s.plannedMoves = planned;
    return s;
}

}  // namespace

int main() {
    const config::RigConfig rig = config::loadRigConfig(config::findDataFile("calib/rig.json"));
    const control::ControllerGains gains = control::defaultControllerGains();
    auto metrics = [&](const twin::Scenario& s) {
        return twin::computeMetrics(twin::runClosedLoop(rig, s, gains), s);
    };

    // The step table for one set of gains.
    auto stepTable = [&](const control::ControllerGains& stepGains) {
        std::printf("%-34s %10s %10s %10s %10s %12s %12s %10s %8s %9s\n", "twin", "plain_s",
                    "planned_s", "plain_os%", "planned_os%", "held_plain_s", "held_plan_s",
                    "held_os%", "click_s", "click_os%");
        for (const testing::WorsePart& v : {testing::kDefaultParts, testing::kSlowCamera,
                                            testing::kGearPlay, testing::kHornsOff}) {
            // Indexed by held * 2 + planned.
            double settle[4] = {0, 0, 0, 0}, overshoot[4] = {0, 0, 0, 0};
            int fell = 0;
            for (int run = 0; run < 4; ++run) {
                for (std::uint64_t seed = 1; seed <= 5; ++seed) {
                    twin::Scenario s = step(run % 2 == 1, run >= 2);
                    v.apply(s.twin);
                    s.seed = seed;
                    const twin::RunMetrics m =
                        twin::computeMetrics(twin::runClosedLoop(rig, s, stepGains), s);
                    fell += m.fell;
                    settle[run] += m.settlingS.value_or(99.0) / 5.0;
                    overshoot[run] += m.overshootPct.value_or(0.0) / 5.0;
                }
            }
            // A click on the held ball's target at four moments of the frame, which the loop
            // sees only from then on; settling counts from the click.
            twin::TwinParams worse;
            v.apply(worse);
            const tuning::ClickedStep clicked =
                tuning::measureClickedStep(rig, worse, stepGains, {1, 2, 3, 4, 5}, 4);
            fell += clicked.fell;
            const double clickS = clicked.meanSettlingS.value_or(99.0);
            const double clickOvershoot = clicked.meanOvershootPct;
            std::printf("%-34s %10.2f %10.2f %10.1f %10.1f %12.2f %12.2f %10.1f %8.3f %9.1f%s\n",
                        v.name, settle[0], settle[1], overshoot[0], overshoot[1], settle[2],
                        settle[3], overshoot[3], clickS, clickOvershoot,
                        fell ? "  (a ball fell)" : "");
        }
    };
    std::printf(
        "10 cm step, default gains, mean of seeds 1-5 (settled: last time outside 5 mm); the\n"
        "controller started with the ball at rest 10 cm out (step), from the ball held there for "
        "3 s (held-step),\nand clicked there: the held step's target changed at four moments of "
        "the frame, seen only from then on\n");
    stepTable(gains);
    // The tuner on the default twin, asked for the fastest within the 3 %: it may serve
    // bolder moves than the shipped ones where its check passes.
    tuning::TuneRequest fastest;
    fastest.overshootPct = 3.0;
    const tuning::TuneResult tuned = tuning::tuneController(rig, twin::TwinParams{}, fastest);
    const control::ControllerGains& t = tuned.chosen.gains;
    std::printf(
        "\nThe same, gains tuned on the default twin (`ballplate tune --overshoot 3`): Kp %.2f, "
        "Kd %.2f,\n  prediction %.0f ms, moves %.0f %% of the tilt at %.1f deg per loop "
        "delay%s\n",
        t.x.kpDegPerCm(), t.x.kdDegSPerCm(), 1e3 * t.estimator.actuationDelayS,
        100.0 * t.moveTiltShare, radToDeg(t.moveTiltPerLoopDelayRad),
        tuned.met ? "" : " (the request was not met)");
    stepTable(t);
    // Why the started step is slower than the clicked one: the loop's first frame comes the
    // camera's latency after the start, and the estimator's offset, still unsure, takes part of
    // the first fast move's transients for the plate's. A click after the ball has been held a
    // while has neither.
    std::printf(
        "  clicked after the ball was held (tuned gains, default twin, seeds 1-5 x 4 "
        "phases):");
    for (double heldS : {0.0, 0.1, 0.2, 0.3, 0.5, 1.0, 3.0}) {
        const tuning::ClickedStep clicked =
            tuning::measureClickedStep(rig, twin::TwinParams{}, t, {1, 2, 3, 4, 5}, 4, 8.0, heldS);
        std::printf(" %.1f s: %.3f s%s", heldS, clicked.meanSettlingS.value_or(99.0),
                    heldS < 3.0 ? "," : "\n");
    }
    // The physical limit beside it: the ball's own physics at the rig's tilt limit and the
    // servos' speed, with no delay and no tilt kept for feedback.
    const twin::Scenario stepScenario = step(true);
    const double fromM = std::hypot(stepScenario.initialBall.xM, stepScenario.initialBall.yM);
    const double tiltRateRadPerS = degToRad(twin::TwinParams{}.servoSpeedDegPerS);
    const bench::FastestStep turning =
        bench::fastestStep(fromM, rig.tiltLimitRad, tiltRateRadPerS, true);
    const bench::FastestStep unflung =
        bench::fastestStep(fromM, rig.tiltLimitRad, tiltRateRadPerS, false);
    std::printf(
        "  physical limit: within 5 mm %.3f s, at rest %.3f s (the whole %.0f deg, servos at "
        "%.0f deg/s, the\n  plate's turn flinging the ball; without the fling %.3f / %.3f s; "
        "bang-bang with no slew %.2f s to rest)\n",
        turning.within5mmS, turning.restS, radToDeg(rig.tiltLimitRad), radToDeg(tiltRateRadPerS),
        unflung.within5mmS, unflung.restS,
        2.0 * std::sqrt(fromM / (kRollingAccelerationMps2 * std::sin(rig.tiltLimitRad))));

    std::printf("\nPaths, RMS error after the first lap (mm), seed 1\n");
    const twin::Scenario circle = twin::builtinScenario("fast-circle");
    std::printf("  circle r 8 cm, 4 s        %s\n",
                bench::figure(metrics(circle).rmsMm, "%.2f").c_str());
    std::printf("  figure-eight r 7 cm, 8 s  %s\n",
                bench::figure(metrics(twin::builtinScenario("figure8")).rmsMm, "%.2f").c_str());
    // Learnt lap by lap: laps 4-20, mean of seeds 1-3 (the lap's own RMS from the path).
    // Commissioned: the rig file says how the ball slows (the default twin's not at all), and a
    // learnt path's offset estimate then drifts more slowly, the slower the camera.
    config::RigConfig commissioned = rig;
    commissioned.rollingDampingPerS = 0.0;
    struct LapFigures {
        double rmsMm = 0.0, repeatingMm = 0.0, varyingMm = 0.0;
    };
    auto learntFromLapFour = [&](twin::Scenario s, bool learn, const config::RigConfig& file,
                                 bool rendered = false) {
        const double lapS = s.trajectory->spec.periodS;
        s.durationS = 20 * lapS;
        s.learnLaps = learn;
        s.renderedCamera = rendered;
        LapFigures mean;
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            s.seed = seed;
            const twin::SimRun run = twin::runClosedLoop(file, s, gains);
            const twin::LapErrorSplit split =
                twin::splitLapError(run, s.trajectory->spec, 3 * lapS);
            mean.rmsMm += 1000.0 * twin::rmsFromPathM(run, s.trajectory->spec, 3 * lapS) / 3.0;
            mean.repeatingMm += 1000.0 * split.repeatingM / 3.0;
            mean.varyingMm += 1000.0 * split.varyingM / 3.0;
        }
        return mean;
    };
    for (const auto& [name, scenario] :
         {std::pair{"circle r 8 cm, 4 s", twin::builtinScenario("fast-circle")},
          std::pair{"figure-eight r 7 cm, 8 s", twin::builtinScenario("figure8")}}) {
        const LapFigures commissionedLearnt = learntFromLapFour(scenario, true, commissioned);
        std::printf(
            "  %-24s  from lap 4 of 20, seeds 1-3: %.2f not learnt, %.2f learnt lap by lap, "
            "%.2f learnt commissioned\n    of which the same each lap %.2f, varying from lap to "
            "lap %.2f (what learning cannot take)\n",
            name, learntFromLapFour(scenario, false, rig).rmsMm,
            learntFromLapFour(scenario, true, rig).rmsMm, commissionedLearnt.rmsMm,
            commissionedLearnt.repeatingMm, commissionedLearnt.varyingMm);
    }
    // Through rendered frames the vision's own error is part of what repeats each lap.
    for (const auto& [name, scenario] : {std::pair{"circle r 8 cm, 4 s", "fast-circle"},
                                         std::pair{"figure-eight r 7 cm, 8 s", "figure8"}}) {
        const LapFigures renderedLearnt =
            learntFromLapFour(twin::builtinScenario(scenario), true, commissioned, true);
        std::printf(
            "  %s, learnt commissioned through rendered frames, laps 4-20, "
            "seeds 1-3: %.2f\n    of which the same each lap %.2f, varying %.2f\n",
            name, renderedLearnt.rmsMm, renderedLearnt.repeatingMm, renderedLearnt.varyingMm);
    }
    // The same learnt circle on drawn rigs, each with the file its commissioning writes: the
    // offset's drift while laps are learnt depends on the camera's rate, so the rigs are
    // grouped by it.
    {
        struct Group {
            const char* name;
            double fromFps, toFps, sumMm = 0.0;
            int rigs = 0;
        };
        Group groups[] = {
            {"under 40 fps", 0.0, 40.0}, {"40-80 fps", 40.0, 80.0}, {"80 fps and over", 80.0, 1e9}};
        double sumMm = 0.0;
        int dropped = 0;
        const std::vector<twin::TwinParams> drawn = twin::drawTwins(20, 2026);
        for (const twin::TwinParams& drawnTwin : drawn) {
            twin::Scenario s = twin::builtinScenario("fast-circle");
            s.durationS = 20 * s.trajectory->spec.periodS;
            s.learnLaps = true;
            s.seed = 7;
            s.twin = drawnTwin;
            const twin::SimRun run =
                twin::runClosedLoop(commission::commissionedRigFile(rig, drawnTwin), s, gains);
            dropped += run.fellAtS.has_value();
            const double mm = 1000.0 * twin::rmsFromPathM(run, s.trajectory->spec,
                                                          3 * s.trajectory->spec.periodS);
            sumMm += mm;
            for (Group& g : groups)
                if (drawnTwin.cameraFps >= g.fromFps && drawnTwin.cameraFps < g.toFps) {
                    g.sumMm += mm;
                    ++g.rigs;
                }
        }
        std::printf(
            "  circle r 8 cm, 4 s, learnt on 20 drawn rigs commissioned (population seed "
            "2026, seed 7), laps 4-20: mean %.2f, %d dropped\n   ",
            sumMm / drawn.size(), dropped);
        for (const Group& g : groups)
            std::printf(" %s %.2f (%d rigs)", g.name, g.rigs ? g.sumMm / g.rigs : 0.0, g.rigs);
        std::printf("\n");
    }
    twin::Scenario square = circle;
    square.trajectory->spec.kind = control::TrajectoryKind::Square;
    square.trajectory->spec.periodS = 8.0;  // 8 cm sides at 4 cm/s
    square.trajectory->spec.radiusM = 0.04;
    square.initialBall = {0.04, -0.04};
    square.durationS = 24.0;
    const twin::RunMetrics sq = metrics(square);
    std::printf("  square 8 cm at 4 cm/s     %s (worst %s)\n",
                bench::figure(sq.rmsMm, "%.2f").c_str(), bench::figure(sq.worstMm, "%.2f").c_str());
    // The hold is noise-limited: one seed's figure scatters by ±0.04 mm, so the mean of five and
    // their range are what compare.
    auto holdOverSeeds = [&](const control::ControllerGains& g, double cameraNoiseM,
                             std::uint64_t firstSeed = 1, std::uint64_t lastSeed = 5) {
        HoldFigure f;
        const double seeds = static_cast<double>(lastSeed - firstSeed + 1);
        for (std::uint64_t seed = firstSeed; seed <= lastSeed; ++seed) {
            twin::Scenario hold = twin::builtinScenario("hold");
            hold.seed = seed;
            hold.twin.cameraNoiseM = cameraNoiseM;
            const double rms =
                twin::computeMetrics(twin::runClosedLoop(rig, hold, g), hold).rmsMm.value_or(99.0);
            f.meanMm += rms / seeds;
            f.lowMm = std::min(f.lowMm, rms);
            f.highMm = std::max(f.highMm, rms);
        }
        return f;
    };
    const double noiseM = twin::TwinParams{}.cameraNoiseM;
    const HoldFigure hold = holdOverSeeds(gains, noiseM);
    control::ControllerGains fullDrift = gains;
    fullDrift.estimator.heldBiasDriftShare = 1.0;
    std::printf("  hold (mean of seeds 1-5)  %.3f (seeds %.3f-%.3f)\n", hold.meanMm, hold.lowMm,
                hold.highMm);
    const HoldFigure atFullDrift = holdOverSeeds(fullDrift, noiseM);
    std::printf("    with the offset drifting as fast held as moving  %.3f (seeds %.3f-%.3f)\n",
                atFullDrift.meanMm, atFullDrift.lowMm, atFullDrift.highMm);
    std::printf("    without camera noise (what the servos alone leave)  %.3f\n",
                holdOverSeeds(gains, 0.0).meanMm);
    // The floor: the best hold any of the loop's settings that trade noise against response
    // reach on this twin and its noise, whatever they would do to a step. The best of many on
    // seeds 1-5 is partly the luck of those seeds, so it is chosen there and measured, beside
    // the shipped gains, on seeds 11-30.
    control::ControllerGains floorGains = gains;
    double bestMm = 1e9;
    std::string floorDesign;
    for (double kp : {1.0, 1.4, 2.0})
        for (double kd : {0.5, 0.7, 1.0})
            for (double accelerationNoise : {0.02, 0.03, 0.1})
                for (double drift : {0.0, 0.007}) {
                    control::ControllerGains g = gains;
                    g.x = g.y = control::PidGains::fromOperatorUnits(kp, 0.0, kd,
                                                                     gains.x.derivativeFilterS);
                    g.estimator.accelerationNoiseMps2 = accelerationNoise;
                    g.estimator.biasDriftMps2PerRootS = drift;
                    g.estimator.heldBiasDriftShare = 1.0;
                    const double mm = holdOverSeeds(g, noiseM).meanMm;
                    if (mm < bestMm) {
                        bestMm = mm;
                        floorGains = g;
                        char text[96];
                        std::snprintf(text, sizeof text,
                                      "Kp %.1f, Kd %.1f, acceleration noise %.2f, drift %.3f", kp,
                                      kd, accelerationNoise, drift);
                        floorDesign = text;
                    }
                }
    const HoldFigure floor = holdOverSeeds(floorGains, noiseM, 11, 30);
    const HoldFigure shipped = holdOverSeeds(gains, noiseM, 11, 30);
    std::printf(
        "    floor: the best of 54 hold designs on seeds 1-5 (%s; %.3f there), on seeds 11-30  "
        "%.3f\n    the hold on seeds 11-30  %.3f, %+.0f %% from the floor\n",
        floorDesign.c_str(), bestMm, floor.meanMm, shipped.meanMm,
        100.0 * (shipped.meanMm - floor.meanMm) / floor.meanMm);

    // Both sensors are noisy (the rendered frames carry sensor noise), so each figure is the mean
    // of seeds 1-5, with the model's shortfall from the rendered figure as a share of the model's.
    std::printf("\nRendered camera and real vision beside the model sensor, mean of seeds 1-5\n");
    auto meanOverSeeds = [&](twin::Scenario s, bool rendered, auto figureOf) {
        s.renderedCamera = rendered;
        double sum = 0.0;
        for (std::uint64_t seed = 1; seed <= 5; ++seed) {
            s.seed = seed;
            sum += figureOf(twin::runClosedLoop(rig, s, gains), s).value_or(99.0);
        }
        return sum / 5.0;
    };
    auto compare = [&](const char* name, const twin::Scenario& s, const char* unit, auto figureOf) {
        const double model = meanOverSeeds(s, false, figureOf);
        const double rendered = meanOverSeeds(s, true, figureOf);
        std::printf("  %-36s model %.2f %s, rendered %.2f %s, %+.0f %%\n", name, model, unit,
                    rendered, unit, 100.0 * (rendered - model) / model);
    };
    auto settling = [](const twin::SimRun& r, const twin::Scenario& s) {
        return twin::computeMetrics(r, s).settlingS;
    };
    auto rms = [](const twin::SimRun& r, const twin::Scenario& s) {
        return twin::computeMetrics(r, s).rmsMm;
    };
    twin::Scenario plannedStep = step(true);
    plannedStep.durationS = 4.0;
    compare("planned 10 cm step settles", plannedStep, "s", settling);
    twin::Scenario circleTwoLaps = circle;
    circleTwoLaps.durationS = 8.0;
    compare("circle r 8 cm, 4 s, RMS", circleTwoLaps, "mm", rms);
    compare("figure-eight r 7 cm, 8 s, RMS", twin::builtinScenario("figure8"), "mm", rms);
    compare("hold, RMS", twin::builtinScenario("hold"), "mm", rms);
    twin::Scenario learnt = circle;
    learnt.durationS = 6 * 4.0;
    learnt.learnLaps = true;
    compare("circle learnt lap by lap, laps 4-6, RMS", learnt, "mm",
            [](const twin::SimRun& r, const twin::Scenario& s) {
                return std::optional(1000.0 * twin::rmsFromPathM(r, s.trajectory->spec, 12.0));
            });
    compare("sequence, slowest target reached", twin::builtinScenario("sequence"), "s",
            [](const twin::SimRun& r, const twin::Scenario&) {
                std::optional<double> slowest;
                for (const auto& target : r.sequence) {
                    if (!target.enteredS)
                        return std::optional<double>();
                    slowest = std::max(slowest.value_or(0.0), *target.enteredS - target.startS);
                }
                return slowest;
            });

    // A path given as fixed setpoints, as a program outside would send it (the stream is
    // recognised and followed through its latest points), beside the same path given as one.
    std::printf(
        "\nSetpoints fed as points: a 6 cm circle in 3 s, RMS from the circle after the "
        "first lap (mm), seed 1\n");
    control::TrajectorySpec ring;
    ring.kind = control::TrajectoryKind::Circle;
    ring.radiusM = 0.06;
    ring.periodS = 3.0;
    auto ringAs = [&](double everyS) {
        twin::Scenario s = twin::builtinScenario("hold");
        s.pushes.clear();
        s.durationS = 9.0;
        s.initialBall = {0.06, 0.0, 0.0, 0.0};
        if (everyS > 0.0)
            s.setpoints = twin::setpointsAlong(ring, everyS, s.durationS);
        else
            s.trajectory = twin::ScheduledTrajectory{ring, 0.0, std::nullopt};
        return 1000.0 * twin::rmsFromPathM(twin::runClosedLoop(rig, s, gains), ring, 3.0);
    };
    const double asPath = ringAs(0.0);
    std::printf("  as a path                 %.2f\n", asPath);
    for (double everyS : {0.020, 0.050, 0.100}) {
        const double asPoints = ringAs(everyS);
        std::printf("  points every %3.0f ms       %.2f (%.2f x the path's)\n", everyS * 1000,
                    asPoints, asPoints / asPath);
    }
    // A 10 cm line sent as points that then stop, at three speeds and rates: how far the ball
    // trails the points while they come (over the 0.2 s before the last but 0.05 s) and passes
    // the end; the same end given once, as a planned move, beside it.
    auto passedEndMm = [](const twin::SimRun& run) {
        double furthestM = -1.0;
        for (const auto& sample : run.samples)
            furthestM = std::max(furthestM, sample.ball.xM);
        return (furthestM - 0.05) * 1000;
    };
    twin::Scenario once = twin::builtinScenario("hold");
    once.pushes.clear();
    once.initialBall = {-0.05, 0.0, 0.0, 0.0};
    once.durationS = 5.0;
    once.setpoints = {{0.0, 0.05, 0.0}};
    std::printf(
        "  a 10 cm line sent as points (seed 1): the ball trails them by ms (mm), passes the end "
        "by mm;\n  the same end given once, as a planned move, is passed by %.1f mm\n",
        passedEndMm(twin::runClosedLoop(rig, once, gains)));
    for (double speedMps : {0.03, 0.05, 0.10}) {
        std::printf("    %2.0f cm/s", speedMps * 100);
        for (double everyS : {0.020, 0.050, 0.100}) {
            twin::Scenario line = once;
            const int points = static_cast<int>(std::round(0.1 / speedMps / everyS));
            line.setpoints.clear();
            for (int k = 0; k <= points; ++k)
                line.setpoints.push_back(
                    {everyS * k, -0.05 + std::min(0.1, speedMps * everyS * k), 0.0});
            const double endS = 0.1 / speedMps;
            line.durationS = endS + 3.0;
            const twin::SimRun run = twin::runClosedLoop(rig, line, gains);
            double behindM = 0.0;
            int samples = 0;
            for (const auto& sample : run.samples)
                if (sample.timeS > endS - 0.25 && sample.timeS < endS - 0.05) {
                    behindM += -0.05 + speedMps * sample.timeS - sample.ball.xM;
                    ++samples;
                }
            behindM /= std::max(1, samples);
            std::printf("   every %3.0f ms: %3.0f ms (%4.1f), %.1f", everyS * 1000,
                        1000 * behindM / speedMps, 1000 * behindM, passedEndMm(run));
        }
        std::printf("\n");
    }

    std::printf("\nSequence: 4 targets 13-16 cm apart (the first 8 cm out), 2 s dwell, 1.5 cm\n");
    const twin::Scenario sequence = twin::builtinScenario("sequence");
    const twin::SimRun run = twin::runClosedLoop(rig, sequence, gains);
    for (std::size_t i = 0; i < run.sequence.size(); ++i) {
        const auto& r = run.sequence[i];
        std::printf(
            "  target %zu: reached %s s after it started, done after %s s\n", i + 1,
            bench::figure(r.enteredS ? std::optional(*r.enteredS - r.startS) : std::nullopt, "%.2f")
                .c_str(),
            bench::figure(r.doneS ? std::optional(*r.doneS - r.startS) : std::nullopt, "%.2f")
                .c_str());
    }
    // A ball that loses speed by itself, with the rig file not knowing it and knowing it (as
    // commissioning's ball step writes it): the estimator and the feedforward make it up.
    std::printf("\nRolling damping 0.4 /s, mean of seeds 1-3: rig file without it -> with it\n");
    config::RigConfig damped = rig;
    damped.rollingDampingPerS = 0.4;
    for (const char* name : {"fast-circle", "figure8", "step", "push"}) {
        double figure[2] = {0.0, 0.0};
        for (int known = 0; known < 2; ++known) {
            for (std::uint64_t seed = 1; seed <= 3; ++seed) {
                twin::Scenario s = twin::builtinScenario(name);
                s.twin.rollingDampingPerS = 0.4;
                s.seed = seed;
                const twin::RunMetrics m =
                    twin::computeMetrics(twin::runClosedLoop(known ? damped : rig, s, gains), s);
                figure[known] += (s.trajectory ? m.rmsMm : m.settlingS).value_or(99.0) / 3.0;
            }
        }
        const bool path = twin::builtinScenario(name).trajectory.has_value();
        std::printf("  %-12s %s %.2f -> %.2f\n", name, path ? "RMS mm " : "settles s", figure[0],
                    figure[1]);
    }
    return 0;
}
