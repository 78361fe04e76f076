// The operator's window under Qt's offscreen platform, on the digital twin: it balances, its panels
// reach the loop, its tuning, calibration and pictures.
#include <QSignalSpy>
#include <QToolButton>
#include <QtCharts/QLineSeries>
#include <chrono>
#include <thread>
#include "../test_time.hpp"
#include "ballplate/pipeline/gains_file.hpp"
#include "gui_fixture.hpp"
#include "tuning_panel.hpp"

using namespace ballplate;
using namespace ballplate::gui;
using namespace ballplate::gui::testing_support;
using ballplate::pipeline::testing_support::shippedAssets;
using ballplate::pipeline::testing_support::shippedRig;

class GuiTest : public WindowTest {
    Q_OBJECT

  private slots:
    // The app starts on the twin and balances: the ball, dropped off-centre, stays on the plate
    // for 20 s of real time and comes to the centre.
    void startsOnTheTwinAndBalances() {
        auto window = open(1.0);
        bool onPlate = true;
        double lastErrorMm = 1e9;
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            onPlate = onPlate && s->twinBallOnPlate;
            lastErrorMm = 1000 * std::hypot(s->twinBallXM, s->twinBallYM);
            last = s;
        });
        QVERIFY(spinUntil([&] { return last && last->timeS >= 20.0; }, 40.0));
        QVERIFY(onPlate);
        QVERIFY2(lastErrorMm < 3.0, qPrintable(QString("ball %1 mm off").arg(lastErrorMm)));
        QVERIFY(last->plateFound);
        QCOMPARE(QString::fromStdString(last->source), QString("digital twin"));
        QVERIFY(!window->cameraPanel()->view()->image().isNull());
        QVERIFY(window->plotsPanel()->stats().rmsErrorMm.value_or(1e9) < 10.0);
    }

    // The window fits a 1280 × 800 laptop screen: panels scroll rather than push it larger.
    void fitsALaptopScreen() {
        auto window = open();
        const QSize least = window->minimumSizeHint();
        QVERIFY2(least.width() <= 1280 && least.height() <= 800,
                 qPrintable(QString("%1 x %2").arg(least.width()).arg(least.height())));
        window->resize(1280, 800);
        QTest::qWait(100);
        QCOMPARE(window->size(), QSize(1280, 800));
    }

    // Typing a gain in the control panel changes the gain the loop itself runs with.
    void gainChangeReachesTheLoop() {
        auto window = open();
        child<QDoubleSpinBox>(window->controlPanel(), "kpX")->setValue(0.9);
        child<QDoubleSpinBox>(window->controlPanel(), "kdY")->setValue(0.55);
        // The loop takes new settings at its next tick; requests run just before a tick.
        control::ControllerGains gains;
        QVERIFY(spinUntil(
            [&] {
                gains = readOnLoop<control::ControllerGains>(
                    window->host(), [](pipeline::ControlLoop& l) { return l.gains(); });
                return std::abs(gains.x.kpDegPerCm() - 0.9) < 1e-9;
            },
            5.0));
        QCOMPARE(gains.y.kdDegSPerCm(), 0.55);
        QCOMPARE(gains.y.kpDegPerCm(), control::defaultControllerGains().y.kpDegPerCm());
    }

    // A gains file (as `ballplate tune --out` writes) comes in whole: both axes, the filter and
    // the estimator's prediction and noise reach the loop; a bad file changes nothing.
    void loadsAGainsFileWhole() {
        auto window = open();
        control::ControllerGains tuned = control::defaultControllerGains();
        tuned.x = tuned.y = control::PidGains::fromOperatorUnits(1.1, 0.0, 0.85, 0.03);
        tuned.estimator.actuationDelayS = 0.042;
        tuned.estimator.accelerationNoiseMps2 = 0.2;
        tuned.estimator.biasDriftMps2PerRootS = 0.03;
        const QTemporaryDir dir;
        const QString path = dir.filePath("tuned.json");
        pipeline::saveGainsFile(path.toStdString(), tuned, "tuned for the test");
        ControlPanel* panel = window->controlPanel();
        QVERIFY(panel->loadGainsFrom(path));
        control::ControllerGains gains;
        QVERIFY(spinUntil(
            [&] {
                gains = readOnLoop<control::ControllerGains>(
                    window->host(), [](pipeline::ControlLoop& l) { return l.gains(); });
                return std::abs(gains.x.kpDegPerCm() - 1.1) < 1e-9;
            },
            5.0));
        QCOMPARE(gains.y.kdDegSPerCm(), 0.85);
        QCOMPARE(gains.x.derivativeFilterS, 0.03);
        QCOMPARE(gains.estimator.actuationDelayS, 0.042);
        QCOMPARE(gains.estimator.accelerationNoiseMps2, 0.2);
        QCOMPARE(gains.estimator.biasDriftMps2PerRootS, 0.03);
        QVERIFY(child<QLabel>(panel, "gainsSource")->text().contains("tuned for the test"));
        QCOMPARE(child<QDoubleSpinBox>(panel, "kpY")->value(), 1.1);

        const QString bad = dir.filePath("bad.json");
        QFile file(bad);
        QVERIFY(file.open(QIODevice::WriteOnly));
        file.write(R"({"schema_version": 1, "gains": {"x": {"kp_deg_per_cm": "fast"}}})");
        file.close();
        QVERIFY(!panel->loadGainsFrom(bad));
        QVERIFY(child<QLabel>(panel, "gainsSource")->text().startsWith("Not loaded"));
        QCOMPARE(window->host().settings().gains.x.kpDegPerCm(), 1.1);
        QCOMPARE(window->host().settings().gains.estimator.actuationDelayS, 0.042);
    }

    // The prediction, a move's turn and share of the tilt and the turn limit (what the tuner may
    // change besides the gains) are shown, under Timing, and set in the Control panel. Editing Kp
    // keeps a loaded 33.3 ms prediction exact though the box shows 33 ms; "none" lifts the limit;
    // one the rig cannot take is refused and changes nothing.
    void controlPanelShowsAndSetsThePredictionAndTheTurns() {
        auto window = open();
        control::ControllerGains tuned = control::defaultControllerGains();
        tuned.estimator.actuationDelayS = 0.0333;
        tuned.moveTiltPerLoopDelayRad = degToRad(4.0);
        tuned.tiltRateLimitRadPerS = degToRad(150.5);
        tuned.moveTiltShare = 0.65;
        const QTemporaryDir dir;
        const QString path = dir.filePath("paced.json");
        pipeline::saveGainsFile(path.toStdString(), tuned, "paced");
        ControlPanel* panel = window->controlPanel();
        bringToFront(panel);
        QVERIFY(!child<QDoubleSpinBox>(panel, "predictionMs")->isVisible());
        child<QToolButton>(panel, "timingToggle")->click();
        QVERIFY(child<QDoubleSpinBox>(panel, "predictionMs")->isVisible());
        QVERIFY(panel->loadGainsFrom(path));
        QCOMPARE(child<QDoubleSpinBox>(panel, "predictionMs")->value(), 33.0);
        QCOMPARE(child<QDoubleSpinBox>(panel, "moveTurn")->value(), 4.0);
        QCOMPARE(child<QDoubleSpinBox>(panel, "turnLimit")->text(), QString("151 °/s"));
        QCOMPARE(child<QDoubleSpinBox>(panel, "moveShare")->value(), 65.0);

        child<QDoubleSpinBox>(panel, "kpX")->setValue(1.2);
        const auto& settings = window->host().settings();
        QCOMPARE(settings.gains.x.kpDegPerCm(), 1.2);
        QCOMPARE(settings.gains.estimator.actuationDelayS, 0.0333);
        QCOMPARE(settings.gains.moveTiltPerLoopDelayRad, degToRad(4.0));
        QCOMPARE(*settings.gains.tiltRateLimitRadPerS, degToRad(150.5));
        QCOMPARE(settings.gains.moveTiltShare, 0.65);

        child<QDoubleSpinBox>(panel, "predictionMs")->setValue(20.0);
        child<QDoubleSpinBox>(panel, "moveTurn")->setValue(2.5);
        child<QDoubleSpinBox>(panel, "moveShare")->setValue(55.0);
        control::ControllerGains gains;
        QVERIFY(spinUntil(
            [&] {
                gains = readOnLoop<control::ControllerGains>(
                    window->host(), [](pipeline::ControlLoop& l) { return l.gains(); });
                return std::abs(gains.estimator.actuationDelayS - 0.020) < 1e-12;
            },
            5.0));
        QCOMPARE(gains.moveTiltPerLoopDelayRad, degToRad(2.5));
        QCOMPARE(gains.moveTiltShare, 0.55);
        QCOMPARE(*gains.tiltRateLimitRadPerS, degToRad(150.5));

        auto* limit = child<QDoubleSpinBox>(panel, "turnLimit");
        limit->setValue(limit->minimum());
        QCOMPARE(limit->text(), QString("none"));
        QVERIFY(!settings.gains.tiltRateLimitRadPerS);
        limit->setValue(5.0);
        QVERIFY2(child<QLabel>(panel, "state")->text().contains("10..5000"),
                 qPrintable(child<QLabel>(panel, "state")->text()));
        QVERIFY(!settings.gains.tiltRateLimitRadPerS);
        limit->setValue(200.0);
        QCOMPARE(*settings.gains.tiltRateLimitRadPerS, degToRad(200.0));
    }

    // Manual tilt is refused while the controller runs; with it off, the twin's plate follows.
    void manualTiltMovesThePlateOnlyWithTheControllerOff() {
        auto window = open();
        ManualPanel* manual = window->manualPanel();
        SnapshotPtr last;
        keepLatest(*window, last);
        QVERIFY(spinUntil([&] { return last && last->mode == pipeline::LoopMode::Balance; }, 10.0));
        QVERIFY(!manual->requestTilt(6.0, -2.0));
        QVERIFY(window->host().settings().mode == pipeline::LoopMode::Balance);
        QVERIFY(!child<QSlider>(manual, "alphaSlider")->isEnabled());

        QVERIFY(window->modeSelector()->choose("Level"));
        QVERIFY(spinUntil([&] { return last->mode == pipeline::LoopMode::Level; }, 5.0));
        QVERIFY(child<QSlider>(manual, "alphaSlider")->isEnabled());
        QVERIFY(manual->requestTilt(6.0, -2.0));
        // Within half a degree: one PCA9685 tick turns a horn 0.44°.
        QVERIFY(spinUntil(
            [&] {
                return last && std::abs(radToDeg(last->twinPlateTilt.alphaRad) - 6.0) < 0.5 &&
                       std::abs(radToDeg(last->twinPlateTilt.betaRad) + 2.0) < 0.5;
            },
            10.0));
        // The panel shows the tilt the camera measures (against the twin's level), while in
        // sight: an earlier test's window may have left another tab in front.
        QVERIFY(bringToFront(manual));
        auto* measured = child<QLabel>(manual, "measured");
        QVERIFY2(spinUntil(
                     [&] {
                         bool ok = false;
                         const double alpha =
                             measured->text().section(QChar(0xB0), 0, 0).toDouble(&ok);
                         return ok && std::abs(alpha - 6.0) < 0.5;
                     },
                     2.0),
                 qPrintable(measured->text()));
        // Keyboard jogging: one step up in α.
        const double stepDeg = child<QDoubleSpinBox>(manual, "jogStep")->value();
        manual->setFocus();
        QTest::keyClick(manual, Qt::Key_Up);
        QCOMPARE(radToDeg(window->host().settings().manualTilt.alphaRad), 6.0 + stepDeg);
    }

    // "This is level" averages the still plate over 30 frames and says how many and how far
    // they spread; with the controller on, the plate is not still, and the window says so.
    void takesTheLevelOverFramesAndShowsItsSpread() {
        auto window = open(2.0);
        auto* state = child<QLabel>(window->manualPanel(), "levelState");
        auto* capture = child<QPushButton>(window->manualPanel(), "captureLevel");
        // The panel shows the level's state only while in sight.
        QVERIFY(bringToFront(window->manualPanel()));
        SnapshotPtr last;
        keepLatest(*window, last);
        QVERIFY(spinUntil([&] { return last && last->plateFound; }, 10.0));
        QVERIFY(!window->manualPanel()->visibleRegion().isEmpty());
        capture->click();  // the controller is on: the plate moves
        QVERIFY(spinUntil([&] { return !last->levelCaptureProblem.empty(); }, 10.0));
        QVERIFY(window->modeSelector()->choose("Level"));
        QVERIFY(spinUntil([&] { return last->mode == pipeline::LoopMode::Level; }, 5.0));
        const double settledAtS = last->timeS + 1.0;  // the plate comes to rest at level
        QVERIFY(spinUntil([&] { return last->timeS > settledAtS; }, 10.0));
        capture->click();
        QVERIFY(spinUntil([&] { return last->levelCaptureFrames > 0; }, 5.0));
        QVERIFY2(spinUntil([&] { return state->text().startsWith("Level from 30 frames"); }, 15.0),
                 qPrintable(state->text()));
        QVERIFY(last->levelReference && last->levelReference->frames == 30);
        qInfo("level from %d frames, spread %.4f deg", last->levelReference->frames,
              last->levelReference->spreadDeg);
        // A ball still rolling hides other corners from frame to frame and the poses scatter,
        // but within what one tracked frame is off at p95 (0.29°); a ball at rest on the still
        // plate leaves identical frames and no spread at all.
        QVERIFY(last->levelReference->spreadDeg >= 0.0 && last->levelReference->spreadDeg < 0.3);
    }

    // The wizard captures the twin's hand-held board by itself, computes, drops the worst view,
    // saves, and the running pipeline takes the new calibration.
    void wizardCalibratesOnRenderedViews() {
        auto window = open(4.0);
        QTest::qWait(300);
        CalibrationWizard* wizard = window->openCalibrationWizard();
        // Opening it turns the controller off: it says so, in the window and on its first page.
        QVERIFY(window->lastMessage().contains("controller is off"));
        QVERIFY(wizard->findChild<QLabel*>("controllerOffNotice"));
        wizard->next();
        QCOMPARE(wizard->currentId(), int(CalibrationWizard::CapturePage));
        QVERIFY(spinUntil(
            [&] { return wizard->session() && wizard->session()->views().size() >= 12; }, 60.0));
        QVERIFY(wizard->grab().save(screenshotDir() + "/wizard_capture.png"));
        wizard->next();
        QCOMPARE(wizard->currentId(), int(CalibrationWizard::ResultPage));
        QVERIFY(wizard->result().has_value());
        const std::size_t before = wizard->session()->views().size();
        wizard->removeWorst();
        QCOMPARE(wizard->session()->views().size(), before - 1);
        const auto& k = wizard->result()->cameraMatrix;
        qInfo("fx %.1f fy %.1f cx %.1f cy %.1f rms %.3f px from %zu views", k(0, 0), k(1, 1),
              k(0, 2), k(1, 2), wizard->result()->reprojectionErrorPx.value_or(-1), before - 1);
        // The twin's camera is fx = fy = 1100, centre (639.5, 359.5): within 1 %, as the
        // vision issue's bound for rendered views is 0.5 % with hand-picked ones.
        QVERIFY(std::abs(k(0, 0) - 1100) < 11 && std::abs(k(1, 1) - 1100) < 11);
        QVERIFY(std::abs(k(0, 2) - 639.5) < 6.4 && std::abs(k(1, 2) - 359.5) < 3.6);
        QVERIFY(wizard->result()->reprojectionErrorPx.value_or(1.0) < 0.5);
        const double fx = k(0, 0);
        QVERIFY(wizard->grab().save(screenshotDir() + "/wizard_result.png"));
        wizard->next();
        // It proposes the user's data folder, never the program's own calib/.
        const QString userCalib =
            QString::fromStdString((config::userDataDir() / "calib").string()) + "/camera_";
        QVERIFY2(wizard->savePath().startsWith(userCalib), qPrintable(wizard->savePath()));
        const QString file = dir_.filePath("camera_test.yml");
        wizard->setSavePath(file);
        wizard->accept();
        QVERIFY(QFile::exists(file));
        QCOMPARE(vision::loadCameraCalibration(file.toStdString()).cameraMatrix(0, 0), fx);
        const double used = readOnLoop<double>(window->host(), [](pipeline::ControlLoop& l) {
            return l.calibration().cameraMatrix(0, 0);
        });
        QCOMPARE(used, fx);
        const bool handHeld = readOnLoop<bool>(window->host(), [](pipeline::ControlLoop& l) {
            return l.twinFeed() && l.twinFeed()->handHeldBoard();
        });
        QVERIFY(!handHeld);
        // The plate is found through the new calibration, its tilt still measured, and that
        // tilt is the twin's own (the wizard held it level) within 0.3° in every snapshot
        // over a second of twin time: no pose left over from the board in hand.
        SnapshotPtr last;
        double worstDeg = 0.0;
        int measured = 0;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            last = s;
            if (!s->plateFound || !s->measuredTiltValid)
                return;
            ++measured;
            worstDeg = std::max(
                {worstDeg, std::abs(radToDeg(s->measuredTilt.alphaRad - s->twinPlateTilt.alphaRad)),
                 std::abs(radToDeg(s->measuredTilt.betaRad - s->twinPlateTilt.betaRad))});
        });
        QVERIFY(spinUntil([&] { return last != nullptr; }, 5.0));
        const double untilS = last->timeS + 1.0;
        QVERIFY(spinUntil([&] { return last->timeS >= untilS; }, 20.0));
        qInfo(
            "after the wizard: %d snapshots with a measured tilt, worst %.3f deg off the "
            "twin's truth",
            measured, worstDeg);
        QVERIFY(measured > 3);
        QVERIFY2(worstDeg < 0.3, qPrintable(QString("%1 deg off").arg(worstDeg)));

        // Profiles and the last session keep the calibration in use: the Source panel names
        // it, and a window started on that session runs with it.
        QCOMPARE(window->sourcePanel()->calibrationFile(), file);
        QCOMPARE(QString::fromStdString(window->currentProfile().calibrationFile), file);
        const QString session = dir_.filePath("wizard_session.json");
        QVERIFY(window->saveProfileFile(session));
        window.reset();
        GuiOptions options;
        options.sessionFile = session;
        MainWindow again(shippedRig(), shippedAssets(), options);
        again.show();
        QCOMPARE(again.sourcePanel()->calibrationFile(), file);
        QVERIFY(spinUntil(
            [&] {
                return readOnLoop<double>(again.host(), [](pipeline::ControlLoop& l) {
                           return l.calibration().cameraMatrix(0, 0);
                       }) == fx;
            },
            10.0));
    }

    // The twin's step and push buttons, for trying a tuning: the setpoint jumps 10 cm, and a push
    // knocks the ball away, after which it comes back.
    void stepAndPushTestATuning() {
        auto window = open(2.0);
        window->controlPanel()->step();
        QCOMPARE(window->host().settings().target.point.xM, 0.05);
        window->controlPanel()->step();
        QCOMPARE(window->host().settings().target.point.xM, -0.05);
        double worstMm = 0.0, lastMm = 1e9;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            lastMm =
                1000 * std::hypot(s->twinBallXM - s->setpoint.xM, s->twinBallYM - s->setpoint.yM);
        });
        QVERIFY(spinUntil([&] { return lastMm < 2.0; }, 15.0));
        window->controlPanel()->pushBall();
        QObject::connect(&window->host(), &LoopHost::snapshotReady,
                         [&](SnapshotPtr) { worstMm = std::max(worstMm, lastMm); });
        QVERIFY(spinUntil([&] { return worstMm > 10.0 && lastMm < 3.0; }, 15.0));
    }

    // The detection panel says what to do and what it sees: after Pick from camera, "click the
    // ball"; the picked window's words give way to the detection's state once a setting moves;
    // a mask that keeps only part of the ball (V min too high keeps its lit side) is warned of,
    // there and in the status bar, not shown as a ball found.
    void detectionSaysWhatToDoAndWarnsOfAPartBall() {
        auto window = open(2.0);
        DetectionPanel* detection = window->detectionPanel();
        QVERIFY(bringToFront(detection));
        SnapshotPtr last;
        keepLatest(*window, last);
        auto* state = child<QLabel>(detection, "state");
        auto* ballState = window->findChild<QLabel*>("ballState");
        QVERIFY(spinUntil([&] { return last && last->ballFound && last->plateFound; }, 10.0));
        QVERIFY2(spinUntil([&] { return state->text().startsWith("ball found"); }, 5.0),
                 qPrintable(state->text()));
        qInfo("the whole ball: r %.1f px found, %.1f px expected", last->overlay.ballRadiusPx,
              last->overlay.ballExpectedRadiusPx);
        QVERIFY(!DetectionPanel::onlyPartOfTheBall(*last));
        QCOMPARE(ballState->text(), QString("ball ✔"));

        child<QPushButton>(detection, "pickColour")->click();
        QVERIFY2(state->text().contains("click the ball"), qPrintable(state->text()));
        detection->pickColour(QPointF(last->overlay.ballCentre.x, last->overlay.ballCentre.y),
                              last);
        QVERIFY2(state->text().startsWith("Picked"), qPrintable(state->text()));
        QTest::qWait(300);
        QVERIFY(state->text().startsWith("Picked"));  // stays a moment, to be read
        child<QSpinBox>(detection, "erode")->setValue(2);
        QVERIFY2(spinUntil([&] { return !state->text().startsWith("Picked"); }, 5.0),
                 qPrintable(state->text()));

        // V min raised step by step keeps less and less of the shaded ball: the lit part alone
        // comes before nothing at all, and is warned of.
        child<QSpinBox>(detection, "erode")->setValue(1);
        auto* valMin = child<QSpinBox>(detection, "valMin");
        bool warned = false;
        for (int v = valMin->value(); v <= 255 && !warned; v += 8) {
            valMin->setValue(v);
            const auto tick = last->tick;
            QVERIFY(spinUntil([&] { return last->tick > tick + 3; }, 5.0));  // the new mask
            QTest::qWait(60);                                                // shown
            const bool part = DetectionPanel::onlyPartOfTheBall(*last);
            QCOMPARE(state->text().contains("only part of the ball"), part);
            if (part) {
                qInfo("V min %d: r %.1f px of %.1f", v, last->overlay.ballRadiusPx,
                      last->overlay.ballExpectedRadiusPx);
                QVERIFY(last->overlay.ballRadiusPx <
                        DetectionPanel::kPartOfTheBall * last->overlay.ballExpectedRadiusPx);
                warned = true;
            }
        }
        QVERIFY2(warned, "no V min kept only part of the ball");
        QVERIFY(spinUntil([&] { return ballState->text().contains("only part"); }, 5.0));
    }

    // The GUI repaint never slows the loop: at the twin's real-time pace, the loop's rate with the
    // window open stays within 5 % of the same loop headless, measured in this run.
    // The loop never waits for the window: with the window's thread held for 1.5 s (this test
    // runs on it; a slow repaint or a modal dialog would hold it so), the loop ticks on, about 45
    // frames of the twin's 30 fps camera. A loop that waited on the window would make none. How
    // fast it runs beside the window is gui_rate_bench's to measure (docs/architecture.md).
    void theLoopRunsOnWhileTheWindowIsBusy() {
        auto window = open(1.0);
        QTRY_VERIFY_WITH_TIMEOUT(window->host().loopTicks() > 0,
                                 static_cast<int>(10000 * ballplate::testing::timeScale()));
        const auto before = window->host().loopTicks();
        std::this_thread::sleep_for(
            std::chrono::milliseconds(static_cast<int>(1500 * ballplate::testing::timeScale())));
        const auto ticksWhileHeld = window->host().loopTicks() - before;
        qInfo("loop ticks while the window's thread was held for 1.5 s: %llu", ticksWhileHeld);
        QVERIFY(ticksWhileHeld >= 10);
    }

    // A picture of each panel, for the README (written to BALLPLATE_SCREENSHOTS or the build).
    void writesPanelScreenshots() {
        auto window = open(1.0);
        window->controlPanel()->step();
        QTest::qWait(3000);
        const QString out = screenshotDir();
        const std::pair<const char*, QWidget*> panels[] = {{"window", window.get()},
                                                           {"source", window->sourcePanel()},
                                                           {"camera", window->cameraPanel()},
                                                           {"top_view", window->topViewPanel()},
                                                           {"detection", window->detectionPanel()},
                                                           {"manual", window->manualPanel()},
                                                           {"control", window->controlPanel()},
                                                           {"plots", window->plotsPanel()}};
        for (const auto& [name, widget] : panels) {
            widget->show();
            widget->raise();
        }
        // Tabbed docks hide their other pages; show each on its own to take its picture.
        for (const auto& [name, widget] : panels) {
            const QImage image = widget->grab().toImage();
            const QString file = out + "/" + name + ".png";
            QVERIFY(image.save(file));
            // A real picture, not a blank: several distinct colours.
            QSet<QRgb> colours;
            for (int y = 0; y < image.height(); y += 7)
                for (int x = 0; x < image.width(); x += 7)
                    colours.insert(image.pixel(x, y));
            QVERIFY2(colours.size() > 3, name);
        }
    }

    // A twin file with more play than the rig file in use knows of: the panel says so at once,
    // and says nothing for a twin the rig file fits.
    void theTuningPanelSaysWhereTheRigFileIsNotTheTwins() {
        auto window = open();
        auto* panel = window->findChild<TuningPanel*>();
        QVERIFY(panel);
        QTemporaryDir dir;
        const QString loose = dir.filePath("loose.json"), fitting = dir.filePath("fitting.json");
        QFile looseFile(loose), fittingFile(fitting);
        QVERIFY(looseFile.open(QIODevice::WriteOnly) && fittingFile.open(QIODevice::WriteOnly));
        looseFile.write(R"({"schema_version": 1, "twin": {"servo_backlash_deg": 1.9}})");
        fittingFile.write(R"({"schema_version": 1, "twin": {"camera_fps": 60}})");
        looseFile.close();
        fittingFile.close();
        QVERIFY(panel->useTwinFile(loose).isEmpty());
        const QString said = child<QLabel>(panel, "figures")->text();
        QVERIFY2(said.contains("play is 0.50 deg in the rig file, 1.90 deg on the twin"),
                 qPrintable(said));
        QCOMPARE(said.count("1.90 deg on the twin"), 3);  // each servo
        QVERIFY(said.contains("not this twin"));
        QVERIFY(panel->useTwinFile(fitting).isEmpty());
        QVERIFY(child<QLabel>(panel, "figures")->text().isEmpty());
    }

    // Tuning designs off the GUI thread, draws the proposed step beside the current one and
    // changes nothing until Apply; Undo puts the previous gains back; an impossible request is
    // refused and cannot be applied.
    void tunesFromTheModelOnlyWhenApplied() {
        auto window = open();
        auto* panel = window->findChild<TuningPanel*>();
        QVERIFY(panel);
        const control::ControllerGains before = window->host().settings().gains;
        child<QDoubleSpinBox>(panel, "settle")->setValue(1.2);
        child<QDoubleSpinBox>(panel, "overshoot")->setValue(5.0);
        QSignalSpy finished(panel, &TuningPanel::designFinished);
        QVERIFY(!child<QPushButton>(panel, "applyButton")->isEnabled());
        child<QPushButton>(panel, "designButton")->click();
        // Wait on the design's own signal; the long guard only stops a hung run.
        QVERIFY(spinUntil([&] { return finished.count() == 1; }, 300.0));
        QVERIFY(panel->result() && panel->result()->met);
        QVERIFY(window->host().settings().gains == before);  // nothing applied by itself

        auto* view = child<QtCharts::QChartView>(panel, "responseChart");
        const auto series = view->chart()->series();
        QCOMPARE(series.size(), 2);
        for (auto* s : series) {
            auto* line = qobject_cast<QtCharts::QLineSeries*>(s);
            QVERIFY(line && line->count() > 100);
            QCOMPARE(line->at(0).y(), 10.0);  // both start from the 10 cm step
            QVERIFY(std::abs(line->at(line->count() - 1).y()) < 0.5);  // and end settled
        }
        QVERIFY(child<QLabel>(panel, "figures")->text().contains("Proposed"));

        const control::ControllerGains proposed = panel->result()->chosen.gains;
        QVERIFY(!(proposed == before));
        child<QPushButton>(panel, "applyButton")->click();
        QVERIFY(window->host().settings().gains == proposed);
        QVERIFY(spinUntil(
            [&] {
                return readOnLoop<control::ControllerGains>(
                           window->host(), [](auto& l) { return l.gains(); }) == proposed;
            },
            5.0));
        QCOMPARE(child<QDoubleSpinBox>(window->controlPanel(), "kpX")->value(),
                 std::round(proposed.x.kpDegPerCm() * 1000) / 1000);
        child<QPushButton>(panel, "undoButton")->click();
        QVERIFY(window->host().settings().gains == before);
        QVERIFY(!child<QPushButton>(panel, "undoButton")->isEnabled());

        child<QDoubleSpinBox>(panel, "settle")->setValue(0.3);
        child<QPushButton>(panel, "designButton")->click();
        QVERIFY(spinUntil([&] { return finished.count() == 2; }, 300.0));
        QVERIFY(!panel->result()->met);
        QVERIFY(child<QLabel>(panel, "figures")->text().contains("Refused"));
        QVERIFY(!child<QPushButton>(panel, "applyButton")->isEnabled());
        QVERIFY(window->host().settings().gains == before);
    }
};

QTEST_MAIN(GuiTest)
#include "gui_test.moc"
