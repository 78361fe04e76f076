// The operator's window on the digital twin: the setpoint's motion (paths, planned moves) and
// the plots that show and time it.
#include <QtCharts/QLineSeries>
#include "gui_fixture.hpp"

using namespace ballplate;
using namespace ballplate::gui;
using namespace ballplate::gui::testing_support;

class GuiMotionTest : public WindowTest {
    Q_OBJECT

  private slots:
    // The line under the target says what a drawn path's laps have taught, as for a generated
    // path.
    void aDrawnPathSaysWhatItsLapsTaught() {
        pipeline::LoopSnapshot s;
        s.mode = pipeline::LoopMode::Balance;
        s.arming = safety::Arming::Armed;
        s.targetKind = pipeline::TargetKind::DrawnPath;
        s.drawnPathPoints = 4;
        s.drawnPathSpeedMps = 0.08;
        s.targetElapsedS = 12.0;
        const QString running("Running the drawn path (4 points) at 8.0 cm/s, for 12 s");
        s.lapsLearnt = -1;
        QCOMPARE(ControlPanel::runningText(s), running);
        s.lapsLearnt = 0;
        QCOMPARE(ControlPanel::runningText(s), running + ", learning from the next lap");
        s.lapsLearnt = 3;
        QCOMPARE(ControlPanel::runningText(s), running + ", learnt from 3 laps");
    }

    // The path generator: choosing a circle makes the loop's setpoint go round it.
    void pathGeneratorDrivesTheSetpoint() {
        auto window = open(2.0);
        SnapshotPtr latest;
        keepLatest(*window, latest);
        QVERIFY(spinUntil([&] { return latest != nullptr; }, 10.0));
        QCOMPARE(ControlPanel::runningText(*latest), QString("Holding (0.0, 0.0) cm"));
        child<QDoubleSpinBox>(window->controlPanel(), "pathRadius")->setValue(4.0);
        child<QComboBox>(window->controlPanel(), "pathKind")->setCurrentIndex(1);  // circle
        const auto& target = window->host().settings().target;
        QVERIFY(target.trajectory && target.trajectory->kind == control::TrajectoryKind::Circle);
        QCOMPARE(target.trajectory->radiusM, 0.04);
        double minAngle = 10, maxAngle = -10;
        bool started = false, onCircle = true;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            // A tick already under way when the path was chosen still holds the old point.
            const bool here = std::abs(std::hypot(s->setpoint.xM, s->setpoint.yM) - 0.04) < 1e-6;
            started = started || here;
            if (!started)
                return;
            onCircle = onCircle && here;
            const double a = std::atan2(s->setpoint.yM, s->setpoint.xM);
            minAngle = std::min(minAngle, a);
            maxAngle = std::max(maxAngle, a);
        });
        QVERIFY(spinUntil([&] { return maxAngle - minAngle > 3.0; }, 15.0));
        QVERIFY(onCircle);
        QVERIFY2(ControlPanel::runningText(*latest).startsWith(
                     "Running a circle, 4.0 cm, 8.0 s a lap: lap "),
                 qPrintable(ControlPanel::runningText(*latest)));
        // Learn laps: a 4 s lap is watched, then learnt from; the setpoint stays the circle's
        // (what the loops aim at moves, not the path); unticked, the learning goes.
        child<QDoubleSpinBox>(window->controlPanel(), "pathPeriod")->setValue(4.0);
        auto* learn = child<QCheckBox>(window->controlPanel(), "learnLaps");
        QVERIFY(!learn->isChecked());
        learn->setChecked(true);
        QVERIFY(window->host().settings().learnLaps);
        QVERIFY(spinUntil(
            [&] {
                return ControlPanel::runningText(*latest).endsWith("learning from the next lap");
            },
            10.0));
        QVERIFY2(spinUntil([&] { return latest->lapsLearnt >= 1; }, 30.0),
                 qPrintable(ControlPanel::runningText(*latest)));
        QVERIFY2(ControlPanel::runningText(*latest).contains(", learnt from "),
                 qPrintable(ControlPanel::runningText(*latest)));
        QVERIFY(onCircle);
        learn->setChecked(false);
        QVERIFY(spinUntil([&] { return latest->lapsLearnt == -1; }, 10.0));
    }

    // The plots scroll with the loop and stand still while paused; the stats box times a step.
    void plotsScrollPauseAndTimeAStep() {
        auto window = open(2.0);
        PlotsPanel* plots = window->plotsPanel();
        auto* view = child<QtCharts::QChartView>(plots, "positionChart");
        auto timeAxis = [&] {
            return static_cast<QtCharts::QValueAxis*>(view->chart()->axes(Qt::Horizontal).front());
        };
        QTest::qWait(1000);
        window->controlPanel()->step();
        QVERIFY(spinUntil([&] { return plots->stats().settlingS.has_value(); }, 15.0));
        qInfo("settling after the step: %.2f s, RMS over the window %.1f mm",
              *plots->stats().settlingS, plots->stats().rmsErrorMm.value_or(-1.0));
        // Inside the 5 mm band the ball has covered at least 4.5 cm from rest, which even the
        // full 20° tilt's 2.01 m/s² takes √(2·0.045 / 2.01) = 0.21 s to do; the planned move
        // enters it in 0.3–0.45 s.
        QVERIFY(*plots->stats().settlingS > 0.21 && *plots->stats().settlingS < 2.0);
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady,
                         [&](SnapshotPtr s) { last = s; });
        QVERIFY(
            spinUntil([&] { return last && last->timeS > 2.5 && timeAxis()->max() > 2.0; }, 10.0));
        const double before = timeAxis()->max();
        child<QCheckBox>(plots, "pause")->setChecked(true);
        QTest::qWait(800);
        QCOMPARE(timeAxis()->max(), before);
        child<QCheckBox>(plots, "pause")->setChecked(false);
        QVERIFY(spinUntil([&] { return timeAxis()->max() > before + 0.5; }, 5.0));
    }

    // The plots as a PlotJuggler user works them: a labelled time axis, a colour for each line,
    // values autoscaled to the data (a held ball's millimetres, not a fixed ±15 cm), wheel zoom
    // about the cursor, drag pan and a cursor readout, also while paused, and a double-click
    // back to following the loop.
    void plotsZoomPanReadAndAutoscale() {
        auto window = open(2.0);
        PlotsPanel* plots = window->plotsPanel();
        QVERIFY(bringToFront(plots));
        auto* view = child<QtCharts::QChartView>(plots, "positionChart");
        QWidget* area = view->viewport();
        SnapshotPtr last;
        keepLatest(*window, last);
        // Ten seconds of a ball held at the centre fill the window.
        QVERIFY(spinUntil([&] { return last && last->timeS > 16.0; }, 40.0));
        auto* timeAxis =
            static_cast<QtCharts::QValueAxis*>(view->chart()->axes(Qt::Horizontal).front());
        QCOMPARE(timeAxis->titleText(), QString("time (s)"));
        QSet<QRgb> colours;
        for (auto* series : view->chart()->series())
            colours.insert(static_cast<QtCharts::QLineSeries*>(series)->pen().color().rgb());
        QCOMPARE(colours.size(), 4);  // ball x, y and their setpoints, each its own
        const auto [low, high] = plots->valueRange(PlotsPanel::Position);
        int points = 0;
        for (auto* series : view->chart()->series())
            for (const QPointF& p : static_cast<QtCharts::QLineSeries*>(series)->points()) {
                QVERIFY2(p.y() >= low && p.y() <= high,
                         qPrintable(QString("%1 outside %2..%3").arg(p.y()).arg(low).arg(high)));
                ++points;
            }
        QVERIFY(points > 100);
        QVERIFY2(high - low < 3.0, qPrintable(QString("a span of %1 cm").arg(high - low)));

        const auto timeAt = [&](QPoint px) {
            return view->chart()->mapToValue(view->chart()->mapFromScene(view->mapToScene(px))).x();
        };
        const QPoint centre = area->rect().center();
        const double atS = timeAt(centre);
        const auto [s0, e0] = plots->timeRange();
        QWheelEvent notch(QPointF(centre), QPointF(area->mapToGlobal(centre)), QPoint(),
                          QPoint(0, 120), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(area, &notch);
        const auto [s1, e1] = plots->timeRange();
        QVERIFY(!plots->following());
        QVERIFY2(std::abs((e1 - s1) - 0.8 * (e0 - s0)) < 1e-6,
                 qPrintable(QString("%1 s of %2").arg(e1 - s1).arg(e0 - s0)));
        // About the cursor: the time under it stays where it was.
        QVERIFY(std::abs((atS - s1) / (e1 - s1) - (atS - s0) / (e0 - s0)) < 1e-6);
        QTest::qWait(400);  // new data does not move a zoomed view
        QCOMPARE(plots->timeRange(), std::make_pair(s1, e1));

        // Paused, a drag to the right by 60 px shows earlier data by 60 px of time.
        child<QCheckBox>(plots, "pause")->setChecked(true);
        const double sPerPx = (e1 - s1) / view->chart()->plotArea().width();
        // (Moves go in as events: QTest::mouseMove moves the cursor, which offscreen is nothing.)
        const auto moveTo = [&](QPoint px, Qt::MouseButtons held) {
            QMouseEvent move(QEvent::MouseMove, QPointF(px), Qt::NoButton, held, Qt::NoModifier);
            QApplication::sendEvent(area, &move);
        };
        QTest::mousePress(area, Qt::LeftButton, Qt::NoModifier, centre);
        moveTo(centre + QPoint(60, 0), Qt::LeftButton);
        QTest::mouseRelease(area, Qt::LeftButton, Qt::NoModifier, centre + QPoint(60, 0));
        const auto [s2, e2] = plots->timeRange();
        QVERIFY2(std::abs((s1 - s2) - 60 * sPerPx) < 2 * sPerPx,
                 qPrintable(QString("moved %1 s for %2").arg(s1 - s2).arg(60 * sPerPx)));
        QCOMPARE(e2 - s2, e1 - s1);

        // The readout names the sample nearest the cursor's time, while paused.
        moveTo(centre, Qt::NoButton);
        const QString readout = plots->readout(PlotsPanel::Position);
        QVERIFY2(readout.startsWith("t "), qPrintable(readout));
        const double readS = readout.section(' ', 1, 1).toDouble();
        QVERIFY2(std::abs(readS - timeAt(centre)) < 0.2,  // snapshots come every 40 ms (0.08 s
                 qPrintable(readout));                    // of twin time at twice real time)

        // A double-click: following again, at the window's length, autoscaled.
        QTest::mouseDClick(area, Qt::LeftButton, Qt::NoModifier, centre);
        QVERIFY(plots->following());
        QVERIFY(!child<QCheckBox>(plots, "pause")->isChecked());
        const auto [s3, e3] = plots->timeRange();
        QCOMPARE(e3 - s3, child<QDoubleSpinBox>(plots, "window")->value());
    }

    // Settling applies to a step: on a path the stats say "a moving target" and time nothing,
    // however long it runs; after a step the figure stands once the ball has settled.
    void settlingIsForStepsNotPaths() {
        auto window = open(2.0);
        PlotsPanel* plots = window->plotsPanel();
        auto* stats = child<QLabel>(plots, "stats");
        child<QComboBox>(window->controlPanel(), "pathKind")->setCurrentIndex(1);  // circle
        SnapshotPtr last;
        keepLatest(*window, last);
        QVERIFY(spinUntil([&] { return last && last->timeS > 4.0; }, 20.0));
        QVERIFY2(stats->text().contains("a moving target"), qPrintable(stats->text()));
        QVERIFY(!plots->stats().settlingS.has_value());
        child<QComboBox>(window->controlPanel(), "pathKind")->setCurrentIndex(0);  // a point
        window->controlPanel()->step();
        QVERIFY(spinUntil([&] { return plots->stats().settlingS.has_value(); }, 15.0));
        const double settled = *plots->stats().settlingS;
        QVERIFY2(settled > 0.21 && settled < 2.0, qPrintable(QString::number(settled)));
        const double settledAt = last->timeS;
        QVERIFY(spinUntil([&] { return last->timeS > settledAt + 2.0; }, 10.0));
        QCOMPARE(*plots->stats().settlingS, settled);
    }

    // Settling is timed from a step on the current clock: a new source starts it afresh.
    void settlingStartsAfreshWithANewSource() {
        auto window = open(2.0);
        PlotsPanel* plots = window->plotsPanel();
        QTest::qWait(500);
        window->controlPanel()->step();
        QVERIFY(spinUntil([&] { return plots->stats().settlingS.has_value(); }, 15.0));
        window->sourcePanel()->applySource();  // the twin again: its clock restarts
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady,
                         [&](SnapshotPtr s) { last = s; });
        QVERIFY(spinUntil([&] { return last && last->timeS < 1.0; }, 10.0));
        QVERIFY(spinUntil([&] { return last->timeS > 2.0; }, 10.0));
        QVERIFY(!plots->stats().settlingS.has_value() || *plots->stats().settlingS >= 0.0);
        // A push on purpose times settling from the push, not from the last step.
        window->controlPanel()->pushBall();
        const double pushedAt = last->timeS;
        QVERIFY(spinUntil([&] { return last->timeS > pushedAt + 0.2; }, 5.0));
        QVERIFY(!plots->stats().settlingS.has_value());
        // Value axes keep decimals: a ±1° range would otherwise read "1, 1, 0, −1, −1", and an
        // autoscaled hold spans millimetres.
        auto* tilt = child<QtCharts::QChartView>(plots, "tiltChart");
        QCOMPARE(static_cast<QtCharts::QValueAxis*>(tilt->chart()->axes(Qt::Vertical).front())
                     ->labelFormat(),
                 QString("%.2f"));
    }

    // A new setpoint is approached along a planned move, whose length the panel shows while
    // the reference travels; with plain steps the setpoint jumps and no move is planned.
    void setpointChangesArePlannedMovesUnlessPlain() {
        auto window = open();
        ControlPanel* control = window->controlPanel();
        SnapshotPtr last;
        double longest = 0.0;
        bool referenceTravelled = false;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            last = s;
            longest = std::max(longest, s->moveDurationS);
            if (s->moveLeftS > 0.0 && std::abs(s->reference.xM - s->setpoint.xM) > 0.01)
                referenceTravelled = true;
        });
        QVERIFY(spinUntil([&] { return last && last->timeS > 2.0; }, 20.0));
        auto* x = child<QDoubleSpinBox>(control, "setpointX");
        x->setValue(x->value() > 0 ? -5.0 : 5.0);
        QVERIFY(spinUntil([&] { return longest > 0.3 && referenceTravelled; }, 20.0));
        QVERIFY(longest < 1.5);
        QVERIFY(spinUntil(
            [&] {
                return child<QLabel>(control, "moveLabel")
                    ->text()
                    .contains("move", Qt::CaseInsensitive);
            },
            5.0));

        child<QCheckBox>(control, "plainSteps")->setChecked(true);
        QVERIFY(!window->host().settings().plannedMoves);
        const double lastTime = last->timeS;
        x->setValue(x->value() > 0 ? -5.0 : 5.0);
        QVERIFY(spinUntil([&] { return last->timeS > lastTime + 1.0; }, 20.0));
        QCOMPARE(last->moveDurationS, 0.0);
        QCOMPARE(last->reference.xM, last->setpoint.xM);
    }
};

QTEST_MAIN(GuiMotionTest)
#include "gui_motion_test.moc"
