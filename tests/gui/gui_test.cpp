// The operator's window under Qt's offscreen platform, on the digital twin, end to end.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QToolBar>
#include <QWheelEvent>
#include <QtCharts/QChartView>
#include <QtCharts/QValueAxis>
#include <QtTest>
#include <atomic>
#include <cmath>
#include <fstream>
#include <future>
#include <thread>

#include "../pipeline/loop_fixture.hpp"
#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/pipeline/loop_service.hpp"
#include "ballplate/vision/top_view.hpp"
#include "calibration_wizard.hpp"
#include "camera_panel.hpp"
#include "control_panel.hpp"
#include "detection_panel.hpp"
#include "gui_test_support.hpp"
#include "image_view.hpp"
#include "main_window.hpp"
#include "manual_panel.hpp"
#include "plots_panel.hpp"
#include "source_panel.hpp"
#include "top_view_panel.hpp"

using namespace ballplate;
using namespace ballplate::gui;
using ballplate::gui::testing_support::spinUntil;
using ballplate::pipeline::testing_support::shippedAssets;
using ballplate::pipeline::testing_support::shippedRig;

namespace {

// A value read on the loop's thread (the loop's own state, not the GUI's copy of it).
template <typename T>
T readOnLoop(LoopHost& host, std::function<T(pipeline::ControlLoop&)> read) {
    auto promise = std::make_shared<std::promise<T>>();
    auto future = promise->get_future();
    host.post([promise, read](pipeline::ControlLoop& loop) { promise->set_value(read(loop)); });
    while (future.wait_for(std::chrono::milliseconds(0)) != std::future_status::ready)
        QTest::qWait(5);
    return future.get();
}

// Where panel pictures for the README go.
QString screenshotDir() {
    const QString out = qEnvironmentVariableIsSet("BALLPLATE_SCREENSHOTS")
                            ? qEnvironmentVariable("BALLPLATE_SCREENSHOTS")
                            : QDir::currentPath() + "/screenshots";
    QDir().mkpath(out);
    return out;
}

template <typename T>
T* child(QWidget* panel, const char* name) {
    T* widget = panel->findChild<T*>(name);
    if (!widget)
        qFatal("no widget %s", name);
    return widget;
}

}  // namespace

class GuiTest : public QObject {
    Q_OBJECT

  private:
    QTemporaryDir dir_;
    std::unique_ptr<MainWindow> open(double twinSpeed = 1.0) {
        GuiOptions options;
        options.twinSpeed = twinSpeed;
        options.sessionFile = dir_.filePath("session.json");
        options.restoreSession = false;
        auto window = std::make_unique<MainWindow>(shippedRig(), shippedAssets(), options);
        window->resize(1600, 1000);
        window->show();
        return window;
    }

  private slots:
    void initTestCase() {
        QVERIFY(dir_.isValid());
        QCoreApplication::setOrganizationName("ballplate-tests");
        QCoreApplication::setApplicationName("gui_tests");
    }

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

    // Manual tilt is refused while the controller runs; with it off, the twin's plate follows.
    void manualTiltMovesThePlateOnlyWithTheControllerOff() {
        auto window = open();
        ManualPanel* manual = window->manualPanel();
        QVERIFY(!manual->requestTilt(6.0, -2.0));
        QVERIFY(window->host().settings().mode == pipeline::LoopMode::Balance);
        QVERIFY(!child<QSlider>(manual, "alphaSlider")->isEnabled());

        child<QCheckBox>(window->controlPanel(), "enable")->setChecked(false);
        QVERIFY(child<QSlider>(manual, "alphaSlider")->isEnabled());
        QVERIFY(manual->requestTilt(6.0, -2.0));
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady,
                         [&](SnapshotPtr s) { last = s; });
        // Within half a degree: one PCA9685 tick turns a horn 0.44°.
        QVERIFY(spinUntil(
            [&] {
                return last && std::abs(radToDeg(last->twinPlateTilt.alphaRad) - 6.0) < 0.5 &&
                       std::abs(radToDeg(last->twinPlateTilt.betaRad) + 2.0) < 0.5;
            },
            10.0));
        // The panel shows the tilt the camera measures (against the twin's level).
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

    // A click on the top view moves the setpoint to the plate point under the cursor; a drag
    // draws a path.
    void topViewClickMovesTheSetpoint() {
        auto window = open();
        ImageView* view = window->topViewPanel()->view();
        const cv::Point2d target = vision::topViewPixel({0.04, -0.03});
        const QPoint at = view->imageToWidget().map(QPointF(target.x, target.y)).toPoint();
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
              k(0, 2), k(1, 2), wizard->result()->reprojectionErrorPx, before - 1);
        // The twin's camera is fx = fy = 1100, centre (639.5, 359.5): within 1 %, as the
        // vision issue's bound for rendered views is 0.5 % with hand-picked ones.
        QVERIFY(std::abs(k(0, 0) - 1100) < 11 && std::abs(k(1, 1) - 1100) < 11);
        QVERIFY(std::abs(k(0, 2) - 639.5) < 6.4 && std::abs(k(1, 2) - 359.5) < 3.6);
        QVERIFY(wizard->result()->reprojectionErrorPx < 0.5);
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
    }

    // Esc stops the plate wherever the focus is; the banner and the mode say so until the
    // operator clears it, and the controller comes back only when asked.
    void escapeStopsThePlateUntilCleared() {
        auto window = open(2.0);
        SnapshotPtr last;
        double steepestDeg = 0.0;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            last = s;
            steepestDeg =
                std::max(steepestDeg, pipeline::testing_support::tiltDeg(s->twinPlateTilt));
        });
        QVERIFY(spinUntil([&] { return last != nullptr; }, 10.0));
        // A target on the far side of the plate from the ball, so the plate must tilt steeply.
        const double farSideXM = last->twinBallXM > 0.0 ? -0.05 : 0.05;
        window->host().changeSettings([farSideXM](pipeline::LoopSettings& s) {
            s.target = {};
            s.target.point.xM = farSideXM;
        });
        QVERIFY(spinUntil([&] { return steepestDeg > 2.0; }, 10.0));
        auto* kp = child<QDoubleSpinBox>(window->controlPanel(), "kpX");
        window->activateWindow();
        kp->setFocus();
        QTest::keyClick(kp, Qt::Key_Escape);
        QVERIFY(spinUntil([&] { return last->stopped && !last->fault.empty(); }, 5.0));
        QVERIFY(window->faultText().contains("E-stop"));
        QCOMPARE(window->modeText(), QString("mode: Stopped"));
        QVERIFY(!child<QCheckBox>(window->controlPanel(), "enable")->isChecked());
        QVERIFY(spinUntil(
            [&] { return pipeline::testing_support::tiltDeg(last->twinPlateTilt) < 0.5; }, 5.0));
        // The stop is in the Tools menu too, and its toolbar cannot be hidden.
        auto* stop = window->findChild<QAction*>("stopAction");
        QVERIFY(stop && !stop->associatedWidgets().isEmpty());
        QVERIFY(!window->findChild<QToolBar*>("safety")->toggleViewAction()->isVisible());
        window->findChild<QAction*>("clearFaultAction")->trigger();
        QVERIFY(spinUntil([&] { return !last->stopped && window->faultText().isEmpty(); }, 5.0));
        QCOMPARE(window->modeText(), QString("mode: Level"));
        child<QCheckBox>(window->controlPanel(), "enable")->setChecked(true);
        QVERIFY(spinUntil([&] { return last->mode == pipeline::LoopMode::Balance; }, 5.0));
    }

    // A value that reaches the loop applies on Enter, not per keystroke: typing "2.5" over a
    // selected 1.400 passes through "2" and "2." on the way.
    void spinBoxesApplyOnEnterOnly() {
        auto window = open();
        auto* kp = child<QDoubleSpinBox>(window->controlPanel(), "kpX");
        window->activateWindow();
        kp->setFocus();
        kp->selectAll();
        QTest::keyClicks(kp, "2.5");
        QTest::qWait(200);
        QCOMPARE(window->host().settings().gains.x.kpDegPerCm(),
                 control::defaultControllerGains().x.kpDegPerCm());
        QTest::keyClick(kp, Qt::Key_Return);
        QCOMPARE(window->host().settings().gains.x.kpDegPerCm(), 2.5);
    }

    // The mouse wheel over a combo box without focus scrolls the panel, and changes nothing.
    void theWheelChangesNothingWithoutFocus() {
        auto window = open();
        auto* path = child<QComboBox>(window->controlPanel(), "pathKind");
        auto* tilt = child<QDoubleSpinBox>(window->controlPanel(), "tiltLimit");
        window->activateWindow();
        child<QCheckBox>(window->controlPanel(), "enable")->setFocus();
        const int before = path->currentIndex();
        const double limitBefore = tilt->value();
        for (QWidget* w : {static_cast<QWidget*>(path), static_cast<QWidget*>(tilt)}) {
            const QPoint at = w->rect().center();
            QWheelEvent wheel(at, w->mapToGlobal(at), QPoint(), QPoint(0, -120), Qt::NoButton,
                              Qt::NoModifier, Qt::NoScrollPhase, false);
            QApplication::sendEvent(w, &wheel);
        }
        QCOMPARE(path->currentIndex(), before);
        QCOMPARE(tilt->value(), limitBefore);
        QVERIFY(!window->host().settings().target.trajectory.has_value());
    }

    // A ball that falls off is announced, not only marked; with none seen the RMS is no number.
    void aBallThatFallsOffIsAnnounced() {
        auto window = open(2.0);
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady,
                         [&](SnapshotPtr s) { last = s; });
        QVERIFY(spinUntil([&] { return last && last->ballFound; }, 5.0));
        window->host().post([](pipeline::ControlLoop& loop) {
            loop.twinFeed()->placeBall(0.149, 0.0);
            loop.twinFeed()->pushBall(0.6, 0.0);
        });
        QVERIFY(spinUntil([&] { return window->lastMessage().contains("fell off"); }, 10.0));
        QVERIFY(child<QLabel>(window.get(), "ballState")->text().contains("fell off"));
        // The stats window is 10 s long by default: once it holds no ball, there is no RMS.
        QVERIFY(
            spinUntil([&] { return !window->plotsPanel()->stats().rmsErrorMm.has_value(); }, 40.0));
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
        // Value axes keep a decimal: a ±1° range would otherwise read "1, 1, 0, −1, −1".
        auto* tilt = child<QtCharts::QChartView>(plots, "tiltChart");
        QCOMPARE(static_cast<QtCharts::QValueAxis*>(tilt->chart()->axes(Qt::Vertical).front())
                     ->labelFormat(),
                 QString("%.1f"));
    }

    // A camera that is not there is reported, and the loop carries on with the twin.
    void aMissingCameraIsReportedAndTheTwinCarriesOn() {
        auto window = open();
        pipeline::CameraChoice choice;
        choice.source = pipeline::FeedKind::Camera;
        choice.index = 9;
        window->sourcePanel()->setCameraChoice(choice, {});
        window->sourcePanel()->applySource();
        QVERIFY(spinUntil([&] { return window->lastMessage().contains("camera"); }, 15.0));
        qInfo("%s", qPrintable(window->lastMessage()));
        const auto ticks = window->host().loopTicks();
        QTest::qWait(500);
        QVERIFY(window->host().loopTicks() > ticks + 5);
        QCOMPARE(QString::fromStdString(window->host().latest()->source), QString("digital twin"));
    }

    // A serial port that is not there is reported; Connect can be tried again.
    void aMissingSerialPortIsReported() {
        auto window = open();
        window->sourcePanel()->connectSerial("/dev/ttyACM-not-here");
        auto* connect = child<QPushButton>(window->sourcePanel(), "connectButton");
        QVERIFY(!connect->isEnabled());
        QVERIFY(spinUntil([&] { return window->lastMessage().contains("cannot connect"); }, 15.0));
        qInfo("%s", qPrintable(window->lastMessage()));
        QVERIFY(spinUntil([&] { return connect->isEnabled(); }, 2.0));
        QCOMPARE(QString::fromStdString(window->host().latest()->rigName), QString("digital twin"));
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

    // The path generator: choosing a circle makes the loop's setpoint go round it.
    void pathGeneratorDrivesTheSetpoint() {
        auto window = open(2.0);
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
        QVERIFY(*plots->stats().settlingS > 0.5 && *plots->stats().settlingS < 2.0);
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

    // A bad profile is refused with a message and changes nothing; a good one applies.
    void badProfileIsRefusedWithAMessage() {
        auto window = open();
        const QString bad = dir_.filePath("bad.json");
        {
            std::ofstream(bad.toStdString())
                << R"({"schema_version": 1, "ball": {"hue_min": 400}})";
        }
        const double kpBefore = window->host().settings().gains.x.kpDegPerCm();
        QVERIFY(!window->loadProfileFile(bad));
        QVERIFY(window->lastMessage().contains("refused"));
        QVERIFY(window->lastMessage().contains("bad.json"));
        bool boxShown = false;
        for (QWidget* w : QApplication::topLevelWidgets())
            boxShown = boxShown || (qobject_cast<QMessageBox*>(w) && w->isVisible());
        QVERIFY(boxShown);
        QCOMPARE(window->host().settings().gains.x.kpDegPerCm(), kpBefore);

        pipeline::Profile good = window->currentProfile();
        good.settings.gains.x = control::PidGains::fromOperatorUnits(1.1, 0.0, 0.6, 0.01);
        good.settings.ball.hsv.satMin = 100;
        const QString goodFile = dir_.filePath("good.json");
        pipeline::saveProfile(goodFile.toStdString(), good);
        QVERIFY(window->loadProfileFile(goodFile));
        QCOMPARE(window->host().settings().gains.x.kpDegPerCm(), 1.1);
        QCOMPARE(child<QDoubleSpinBox>(window->controlPanel(), "kpX")->value(), 1.1);
        QCOMPARE(child<QSpinBox>(window->detectionPanel(), "satMin")->value(), 100);
    }

    // Telemetry goes to CSV, one row per tick.
    // Record → Stream telemetry: every tick as JSON to a UDP port (PlotJuggler's convention),
    // read here through a real socket; a target that is not one is refused with a message.
    void streamsTelemetryOverUdp() {
        auto window = open(2.0);
        const int listener = ::socket(AF_INET, SOCK_DGRAM, 0);
        QVERIFY(listener >= 0);
        sockaddr_in address{};
        address.sin_family = AF_INET;
        address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        QCOMPARE(::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
        socklen_t length = sizeof address;
        ::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length);
        const int port = ntohs(address.sin_port);
        QVERIFY(!window->startStreaming("127.0.0.1"));  // no port
        QVERIFY(window->lastMessage().contains("HOST:PORT"));
        QVERIFY(window->startStreaming(QString("127.0.0.1:%1").arg(port)));
        const auto ticksBefore = window->host().loopTicks();
        int datagrams = 0;
        QString last;
        QVERIFY(spinUntil(
            [&] {
                char buffer[4096];
                for (ssize_t n; (n = ::recv(listener, buffer, sizeof buffer, MSG_DONTWAIT)) > 0;) {
                    ++datagrams;
                    last = QString::fromUtf8(buffer, static_cast<int>(n));
                }
                return datagrams >= 30;
            },
            20.0));
        window->stopStreaming();
        ::close(listener);
        QVERIFY(window->host().loopTicks() - ticksBefore >= 30u);
        QVERIFY2(last.startsWith("{\"timestamp\":") && last.contains("\"ball_x_m\":"),
                 qPrintable(last));
    }

    void recordsTelemetry() {
        auto window = open();
        const QString csv = dir_.filePath("telemetry.csv");
        QVERIFY(window->startRecording(csv, dir_.filePath("raw.avi")));
        const auto ticksBefore = window->host().loopTicks();
        QVERIFY(spinUntil([&] { return window->host().loopTicks() >= ticksBefore + 40; }, 20.0));
        window->stopRecording();
        const auto ticks = window->host().loopTicks() - ticksBefore;
        std::ifstream in(csv.toStdString());
        int lines = 0;
        for (std::string line; std::getline(in, line);)
            ++lines;
        QVERIFY2(std::abs((lines - 1) - static_cast<long>(ticks)) <= 2,
                 qPrintable(QString("%1 rows for %2 ticks").arg(lines - 1).arg(ticks)));
        QVERIFY(QFileInfo(dir_.filePath("raw.avi")).size() > 10000);
    }

    // Closing levels the plate, stops the loop and saves the session.
    void closingLevelsThePlate() {
        auto window = open();
        child<QCheckBox>(window->controlPanel(), "enable")->setChecked(false);
        QVERIFY(window->manualPanel()->requestTilt(9.0, 0.0));
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady,
                         [&](SnapshotPtr s) { last = s; });
        QVERIFY(
            spinUntil([&] { return last && radToDeg(last->twinPlateTilt.alphaRad) > 8.0; }, 10.0));
        window->close();
        QVERIFY(!window->host().running());
        const auto& pose = window->host().service().loop().twinFeed()->twin().platePose();
        QVERIFY(radToDeg(std::hypot(pose.alphaRad, pose.betaRad)) < 0.5);
        QVERIFY(QFile::exists(dir_.filePath("session.json")));
        QVERIFY(
            pipeline::loadProfile(dir_.filePath("session.json").toStdString()).validate().empty());
    }

    // What the operator set is there again at the next start, and so is the window layout.
    void restoresTheLastSession() {
        const QString session = dir_.filePath("restore_session.json");
        GuiOptions options;
        options.sessionFile = session;
        options.restoreSession = false;
        {
            MainWindow first(shippedRig(), shippedAssets(), options);
            first.show();
            child<QDoubleSpinBox>(first.controlPanel(), "kpX")->setValue(1.25);
            child<QSpinBox>(first.detectionPanel(), "hueMax")->setValue(20);
            first.close();
        }
        QVERIFY(QSettings().contains("window/state"));
        options.restoreSession = true;
        MainWindow second(shippedRig(), shippedAssets(), options);
        QCOMPARE(second.host().settings().gains.x.kpDegPerCm(), 1.25);
        QCOMPARE(second.host().settings().ball.hsv.hueMax, 20);
        QCOMPARE(child<QSpinBox>(second.detectionPanel(), "hueMax")->value(), 20);
        second.close();
    }

    // A recorded video plays back through the whole pipeline; when it ends the twin takes over.
    void playsARecordedVideoBack() {
        auto window = open(1.0);
        const QString video = dir_.filePath("playback.avi");
        QVERIFY(window->startRecording(dir_.filePath("playback.csv"), video));
        // Sixty ticks of the loop (two seconds of the twin's camera), however slow the machine.
        const auto startTicks = window->host().loopTicks();
        QVERIFY(spinUntil([&] { return window->host().loopTicks() >= startTicks + 60; }, 20.0));
        window->stopRecording();
        pipeline::CameraChoice choice;
        choice.source = pipeline::FeedKind::Recording;
        choice.videoPath = video.toStdString();
        window->sourcePanel()->setCameraChoice(
            choice,
            QString::fromStdString(ballplate::testing::sourcePath("calib/twin_camera.yml")));
        window->sourcePanel()->applySource();
        int played = 0, withBall = 0;
        SnapshotPtr last;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            last = s;
            if (s->source == choice.videoPath) {
                ++played;
                withBall += s->ballFound && s->plateFound;
            }
        });
        QVERIFY(spinUntil([&] { return played > 0 && last->source == "digital twin"; }, 15.0));
        QVERIFY2(played > 20 && withBall >= played - 1,
                 qPrintable(QString("%1 shown, %2 with plate and ball").arg(played).arg(withBall)));
        QVERIFY(window->lastMessage().contains("ended"));
    }

    // A profile keeps a camera's level reference: loaded with a recording of the twin, the loop
    // measures the recorded plate's tilt against it, and saving the profile keeps it.
    void aProfileBringsItsLevelReferenceToTheCamera() {
        auto window = open(2.0);
        // Four seconds of twin time: the dropped ball has come to the centre, the plate is
        // near level.
        QVERIFY(spinUntil(
            [&] { return window->host().latest() && window->host().latest()->timeS > 4.0; }, 20.0));
        const QString video = dir_.filePath("level.avi");
        QVERIFY(window->startRecording(dir_.filePath("level.csv"), video));
        const auto startTicks = window->host().loopTicks();
        QVERIFY(spinUntil([&] { return window->host().loopTicks() >= startTicks + 45; }, 20.0));
        window->stopRecording();
        pipeline::Profile profile = window->currentProfile();
        QVERIFY(!profile.levelReference);  // the twin's own level is not the profile's
        profile.camera.source = pipeline::FeedKind::Recording;
        profile.camera.videoPath = video.toStdString();
        profile.calibrationFile = ballplate::testing::sourcePath("calib/twin_camera.yml");
        // The twin's true level turned 5° about the board's x: a plate near level then measures
        // about 5°, which only the loaded reference can explain.
        const double a = degToRad(5.0);
        profile.levelReference =
            pipeline::makeTwinFeed(shippedRig(), shippedAssets(), 0.0)->levelReference();
        profile.levelReference->boardToCamera =
            profile.levelReference->boardToCamera *
            cv::Matx33d(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
        const QString file = dir_.filePath("camera_profile.json");
        pipeline::saveProfile(file.toStdString(), profile);
        QVERIFY(window->loadProfileFile(file));
        int measured = 0;
        double lowDeg = 90.0, highDeg = 0.0;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            if (s->source != profile.camera.videoPath || !s->measuredTiltValid)
                return;
            ++measured;
            const double deg =
                radToDeg(std::hypot(s->measuredTilt.alphaRad, s->measuredTilt.betaRad));
            lowDeg = std::min(lowDeg, deg);
            highDeg = std::max(highDeg, deg);
        });
        QVERIFY(spinUntil([&] { return measured > 10; }, 10.0));
        // 5° give or take the plate's own small tilts while it holds the ball.
        QVERIFY2(lowDeg > 4.0 && highDeg < 6.0,
                 qPrintable(QString("%1 to %2 deg").arg(lowDeg).arg(highDeg)));
        const auto kept = window->currentProfile().levelReference;
        QVERIFY(kept.has_value());
        QVERIFY(cv::norm(kept->boardToCamera - profile.levelReference->boardToCamera) < 1e-12);
    }

    // The GUI repaint never slows the loop: at the twin's real-time pace, the loop's rate with the
    // window open stays within 5 % of the same loop headless, measured in this run.
    void guiDoesNotSlowTheLoop() {
        const auto rig = shippedRig();
        const auto assets = shippedAssets();
        double headlessHz = 0.0;
        {
            pipeline::LoopService service(
                std::make_unique<pipeline::ControlLoop>(rig, assets.board, assets.camera,
                                                        pipeline::makeTwinFeed(rig, assets, 1.0)),
                pipeline::LoopSettings{});
            std::thread worker([&] { service.run(); });
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
            const auto start = service.ticks();
            QElapsedTimer timer;
            timer.start();
            std::this_thread::sleep_for(std::chrono::seconds(4));
            headlessHz = (service.ticks() - start) / (timer.elapsed() / 1000.0);
            service.stop();
            worker.join();
        }
        auto window = open(1.0);
        QTest::qWait(500);
        const auto start = window->host().loopTicks();
        QElapsedTimer timer;
        timer.start();
        QTest::qWait(4000);
        const double guiHz = (window->host().loopTicks() - start) / (timer.elapsed() / 1000.0);
        qInfo("loop rate: headless %.2f Hz, with the GUI %.2f Hz (%.1f %%)", headlessHz, guiHz,
              100.0 * guiHz / headlessHz);
        QVERIFY(guiHz >= 0.95 * headlessHz);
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
};

QTEST_MAIN(GuiTest)
#include "gui_test.moc"
