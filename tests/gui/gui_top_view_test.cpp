// The operator's window's top view, on the digital twin: clicks set the setpoint or build
// sequences of points and paths, and hovering previews a move's duration.
#include "control_panel.hpp"
#include "gui_fixture.hpp"

using namespace ballplate;
using namespace ballplate::gui;
using namespace ballplate::gui::testing_support;

class GuiTopViewTest : public WindowTest {
    Q_OBJECT

    // The widget pixel of the top view `view` over the plate point (xM, yM).
    static QPoint widgetAt(ImageView* view, double xM, double yM) {
        const cv::Point2d px = vision::topViewPixel({xM, yM});
        return view->imageToWidget().map(QPointF(px.x, px.y)).toPoint();
    }

    // The window on the twin at twice real time, its top view in front, once the plate is seen;
    // `last` then keeps the latest snapshot. Null when the panel or the plate cannot be shown.
    std::unique_ptr<MainWindow> openOnTheTopView(SnapshotPtr& last) {
        auto window = open(2.0);
        if (!bringToFront(window->topViewPanel()))
            return nullptr;
        keepLatest(*window, last);
        if (!spinUntil([&] { return last && last->plateFound; }, 10.0))
            return nullptr;
        return window;
    }

  private slots:
    // A click on the top view moves the setpoint to the plate point under the cursor; a drag
    // draws a path.
    void topViewClickMovesTheSetpoint() {
        auto window = open();
        ImageView* view = window->topViewPanel()->view();
        const QPoint at = widgetAt(view, 0.04, -0.03);
        QTest::mouseClick(view, Qt::LeftButton, {}, at);
        const auto& point = window->host().settings().target.point;
        // One widget pixel is at most a millimetre of plate here.
        QVERIFY2(std::abs(point.xM - 0.04) < 0.001 && std::abs(point.yM + 0.03) < 0.001,
                 qPrintable(QString("setpoint %1, %2").arg(point.xM).arg(point.yM)));
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady,
                         [&](SnapshotPtr s) { last = s; });
        QVERIFY(
            spinUntil([&] { return last && std::abs(last->setpoint.xM - point.xM) < 1e-9; }, 5.0));

        QTest::mousePress(view, Qt::LeftButton, {}, at);
        for (int i = 1; i <= 20; ++i) {
            QMouseEvent move(QEvent::MouseMove, at + QPoint(0, -5 * i), Qt::NoButton,
                             Qt::LeftButton, Qt::NoModifier);
            QApplication::sendEvent(view, &move);
        }
        QTest::mouseRelease(view, Qt::LeftButton, {}, at + QPoint(0, -100));
        QVERIFY(window->host().settings().target.drawnPath.size() > 3);
    }

    // Hovering over the top view tells how long the planned move to that point would take
    // before any click; the move the click then starts takes that long.
    void topViewPreviewsAMovesDurationBeforeTheClick() {
        auto window = open(2.0);
        TopViewPanel* top = window->topViewPanel();
        QVERIFY(bringToFront(top));
        SnapshotPtr last;
        double planned = 0.0;
        double toX = 0.0;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            last = s;
            if (toX != 0.0 && std::abs(s->setpoint.xM - toX) < 0.002)  // the clicked target's move
                planned = std::max(planned, s->moveDurationS);
        });
        QVERIFY(spinUntil([&] { return last && last->timeS > 2.0; }, 20.0));
        ImageView* view = top->view();
        const double x = last->setpoint.xM > 0.0 ? -0.06 : 0.06;
        const cv::Point2d px = vision::topViewPixel({x, 0.03});
        const QPoint widget = view->imageToWidget().map(QPointF(px.x, px.y)).toPoint();
        // The mouse passing over the view, no button down (QTest::mouseMove only moves the
        // cursor on the offscreen platform).
        QMouseEvent hover(QEvent::MouseMove, widget, Qt::NoButton, Qt::NoButton, Qt::NoModifier);
        QApplication::sendEvent(view, &hover);
        const QString preview = child<QLabel>(top, "movePreview")->text();
        const QRegularExpression pattern("a ([0-9.]+) s move of ([0-9.]+) cm");
        const auto match = pattern.match(preview);
        QVERIFY2(match.hasMatch(), qPrintable(preview));
        const double previewS = match.captured(1).toDouble();
        const double cm = 100.0 * std::hypot(x - last->setpoint.xM, 0.03 - last->setpoint.yM);
        QVERIFY2(std::abs(match.captured(2).toDouble() - cm) < 0.1, qPrintable(preview));
        QVERIFY(previewS > 0.3 && previewS < 1.5);
        QVERIFY(std::abs(window->host().settings().target.point.xM - x) > 0.01);  // not applied
        QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, widget);
        toX = window->host().settings().target.point.xM;  // the clicked pixel's plate point
        QVERIFY(std::abs(toX - x) < 0.002);
        QVERIFY(spinUntil([&] { return planned > 0.0; }, 10.0));
        // The click was a pixel's rounding away from the hovered point: the same move, give or
        // take that pixel's share of it.
        QVERIFY2(std::abs(planned - previewS) < 0.02,
                 qPrintable(QString("previewed %1 s, planned %2 s").arg(previewS).arg(planned)));
        // Over the setpoint itself there is no move to preview.
        QVERIFY(spinUntil([&] { return std::abs(last->setpoint.xM - toX) < 1e-9; }, 5.0));
        const cv::Point2d here = vision::topViewPixel({last->setpoint.xM, last->setpoint.yM});
        QCOMPARE(top->previewMove(QPointF(here.x, here.y)), QString("The setpoint is here"));
        // With plain steps the preview says so (for a point away from the setpoint now there).
        child<QCheckBox>(window->controlPanel(), "plainSteps")->setChecked(true);
        const cv::Point2d away = vision::topViewPixel({-x, 0.03});
        QVERIFY(top->previewMove(QPointF(away.x, away.y)).startsWith("A click here: a plain step"));
    }

    // The targets' numbers read on the plate at the size the top view has: screen-sized type
    // (at least 12 px tall) on a dark box, light figures, whatever the view's scale.
    void topViewTargetNumbersAreReadable() {
        SnapshotPtr last;
        auto window = openOnTheTopView(last);
        QVERIFY(window);
        TopViewPanel* top = window->topViewPanel();
        child<QCheckBox>(sequencePanel(*window), "addTargets")->setChecked(true);
        ImageView* view = top->view();
        for (const auto& [xM, yM] : {std::pair{0.05, 0.0}, std::pair{-0.04, 0.04}})
            QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, widgetAt(view, xM, yM));
        QCOMPARE(top->draftTargets().size(), std::size_t(2));
        const QImage shown = view->grab().toImage();  // paints, and notes where the numbers went
        const std::vector<QRect> labels = top->targetLabelsShown();
        QCOMPARE(labels.size(), std::size_t(2));
        const double scale = view->imageToWidget().m11();
        qInfo("the top view at %.2f of its image; labels %d and %d px tall", scale,
              labels[0].height(), labels[1].height());
        for (const QRect& label : labels) {
            QVERIFY2(label.height() >= 12, qPrintable(QString("%1 px").arg(label.height())));
            int dark = 0, light = 0, all = 0;
            for (int y = label.top() + 1; y < label.bottom(); ++y)
                for (int x = label.left() + 1; x < label.right(); ++x) {
                    const int grey = qGray(shown.pixel(x, y));
                    dark += grey < 80;
                    light += grey > 200;
                    ++all;
                }
            QVERIFY2(dark > all / 2 && light > all / 20,
                     qPrintable(QString("%1 dark, %2 light of %3").arg(dark).arg(light).arg(all)));
        }
    }

    // With "Clicks add targets", clicks on the top view build a sequence that runs only on Run;
    // the panel then tells which target is on and when all are done; a plain click afterwards
    // is a setpoint again and ends the sequence.
    void topViewClicksBuildAndRunASequence() {
        SnapshotPtr last;
        auto window = openOnTheTopView(last);
        QVERIFY(window);
        TopViewPanel* top = window->topViewPanel();
        child<QCheckBox>(sequencePanel(*window), "addTargets")->setChecked(true);
        child<QDoubleSpinBox>(sequencePanel(*window), "sequenceDwell")->setValue(0.5);
        ImageView* view = top->view();
        auto clickAt = [&](double xM, double yM) {
            QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, widgetAt(view, xM, yM));
        };
        clickAt(0.05, 0.0);
        clickAt(-0.04, 0.04);
        QCOMPARE(top->draftTargets().size(), std::size_t(2));
        QVERIFY(window->host().settings().target.sequence.empty());  // nothing runs yet
        child<QPushButton>(sequencePanel(*window), "runSequence")->click();
        QCOMPARE(window->host().settings().target.sequence.size(), std::size_t(2));
        QVERIFY(top->draftTargets().empty());
        QVERIFY(spinUntil([&] { return last->sequenceTargets == 2; }, 10.0));
        QVERIFY(spinUntil(
            [&] {
                return child<QLabel>(sequencePanel(*window), "sequenceState")
                    ->text()
                    .startsWith("Target");
            },
            5.0));
        // What runs is said as the loop runs it, and the emptied draft is not "no targets".
        QVERIFY2(ControlPanel::runningText(*last).startsWith("Running a sequence: target "),
                 qPrintable(ControlPanel::runningText(*last)));
        QCOMPARE(child<QLabel>(sequencePanel(*window), "sequenceList")->text(),
                 QString("the sequence runs; click to plan another"));
        QVERIFY(spinUntil([&] { return last->sequenceFinished; }, 30.0));
        QVERIFY(last->sequenceSucceeded);
        QVERIFY2(ControlPanel::runningText(*last).startsWith("Sequence done: 2 targets in "),
                 qPrintable(ControlPanel::runningText(*last)));
        QVERIFY(spinUntil(
            [&] {
                return child<QLabel>(sequencePanel(*window), "sequenceState")
                    ->text()
                    .startsWith("Sequence done");
            },
            5.0));
        child<QCheckBox>(sequencePanel(*window), "addTargets")->setChecked(false);
        clickAt(0.02, 0.02);
        QVERIFY(window->host().settings().target.sequence.empty());
        QVERIFY(std::abs(window->host().settings().target.point.xM - 0.02) < 0.002);
        QVERIFY(spinUntil([&] { return ControlPanel::runningText(*last).startsWith("Holding ("); },
                          5.0));
    }

    // A click can add a path round the clicked point for some laps: one that would leave the
    // plate is refused, the lap is drawn where it runs, the loop runs it and then the next
    // point, and the profile keeps the sequence.
    void topViewSequencesRunPathsRoundClickedPoints() {
        SnapshotPtr last;
        auto window = openOnTheTopView(last);
        QVERIFY(window);
        TopViewPanel* top = window->topViewPanel();
        ImageView* view = top->view();
        auto clickAt = [&](double xM, double yM) {
            QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, widgetAt(view, xM, yM));
        };
        child<QCheckBox>(sequencePanel(*window), "addTargets")->setChecked(true);
        child<QDoubleSpinBox>(sequencePanel(*window), "sequenceDwell")->setValue(0.5);
        auto* kind = child<QComboBox>(sequencePanel(*window), "targetKind");
        QVERIFY(!child<QDoubleSpinBox>(sequencePanel(*window), "targetRadius")->isEnabled());
        kind->setCurrentIndex(kind->findText("circle"));
        QVERIFY(child<QDoubleSpinBox>(sequencePanel(*window), "targetRadius")->isEnabled());
        child<QDoubleSpinBox>(sequencePanel(*window), "targetRadius")->setValue(4.0);
        child<QDoubleSpinBox>(sequencePanel(*window), "targetPeriod")->setValue(3.0);
        child<QSpinBox>(sequencePanel(*window), "targetLaps")->setValue(1);
        clickAt(0.10, 0.0);  // 4 cm round 10 cm out reaches 14 cm: past where the ball may go
        QVERIFY(top->draftTargets().empty());
        QVERIFY(child<QLabel>(sequencePanel(*window), "sequenceList")
                    ->text()
                    .contains("leaves the plate"));
        const double cx = 0.03, cy = -0.01;
        clickAt(cx, cy);
        kind->setCurrentIndex(kind->findText("point"));
        clickAt(-0.05, 0.03);
        QCOMPARE(top->draftTargets().size(), std::size_t(2));
        const control::SequenceTarget lap = top->draftTargets()[0];
        QVERIFY(lap.path && lap.path->kind == control::TrajectoryKind::Circle);
        QVERIFY(std::abs(lap.path->centreXM - cx) < 0.002 &&
                std::abs(lap.path->centreYM - cy) < 0.002);
        QCOMPARE(lap.path->radiusM, 0.04);
        QCOMPARE(lap.laps, 1);
        QVERIFY(!top->draftTargets()[1].path);

        child<QPushButton>(sequencePanel(*window), "runSequence")->click();
        QCOMPARE(window->host().settings().target.sequence.size(), std::size_t(2));
        // The running lap is drawn in cyan on its circle, and not inside it.
        auto cyanNear = [&](const QImage& image, QPoint at) {
            for (int dy = -3; dy <= 3; ++dy)
                for (int dx = -3; dx <= 3; ++dx) {
                    const QColor c = image.pixelColor(at + QPoint(dx, dy));
                    // Cyan, however blended with the board under it by the view's scaling.
                    if (c.green() - c.red() > 60 && c.blue() - c.red() > 80)
                        return true;
                }
            return false;
        };
        const QImage drawn = view->grab().toImage();
        const double r = lap.path->radiusM;
        for (double a : {0.0, 0.5 * M_PI, M_PI, 1.5 * M_PI})
            QVERIFY(cyanNear(drawn, widgetAt(view, lap.path->centreXM + r * std::cos(a),
                                             lap.path->centreYM + r * std::sin(a))));
        for (double a : {M_PI, 0.5 * M_PI, 1.5 * M_PI})
            QVERIFY(!cyanNear(drawn, widgetAt(view, lap.path->centreXM + 0.6 * r * std::cos(a),
                                              lap.path->centreYM + 0.6 * r * std::sin(a))));

        // While the lap runs the setpoint goes round the circle; then the point is reached.
        double minX = 1.0, maxX = -1.0, minY = 1.0, maxY = -1.0;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            if (s->sequenceTargets == 2 && s->sequenceIndex == 0 && !s->sequenceFinished) {
                minX = std::min(minX, s->setpoint.xM), maxX = std::max(maxX, s->setpoint.xM);
                minY = std::min(minY, s->setpoint.yM), maxY = std::max(maxY, s->setpoint.yM);
            }
        });
        QVERIFY(
            spinUntil([&] { return last->sequenceTargets == 2 && last->sequenceFinished; }, 60.0));
        QVERIFY(last->sequenceSucceeded);
        // The extremes of a 4 cm circle are missed by r·(1 − cos(Δ/2)): 4 mm allows a dozen frames
        // (4° each) the window did not see in a row.
        QVERIFY2(std::abs(maxX - minX - 2 * r) < 0.004 && std::abs(maxY - minY - 2 * r) < 0.004,
                 qPrintable(QString("setpoint spans %1 × %2 m").arg(maxX - minX).arg(maxY - minY)));
        QVERIFY(std::hypot(last->ballXM + 0.05, last->ballYM - 0.03) < 0.015);

        // The profile keeps the sequence; loading it brings it back to run, not running.
        const QString file = dir_.filePath("laps.json");
        QVERIFY(window->saveProfileFile(file));
        child<QPushButton>(sequencePanel(*window), "clearSequence")->click();
        QVERIFY(window->host().settings().target.sequence.empty());
        QVERIFY(window->loadProfileFile(file));
        QVERIFY(window->host().settings().target.sequence.empty());
        const auto& loaded = top->draftTargets();
        QCOMPARE(loaded.size(), std::size_t(2));
        QCOMPARE(loaded[1].dwellS, 0.5);
        QCOMPARE(loaded[0].timeoutS, 10.0 + 3.0);  // the time-out beyond its one lap
        QVERIFY(loaded[0].path && *loaded[0].path == *lap.path && loaded[0].laps == 1);
    }
};

QTEST_MAIN(GuiTopViewTest)
#include "gui_top_view_test.moc"
