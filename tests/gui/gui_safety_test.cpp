// The operator's window stopping the plate and refusing input traps: Esc, Enter-only values, the
// wheel, a ball lost, a missing camera or port, closing.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QTimer>
#include <QToolButton>

#include "ballplate/common/version.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/link/serial_port.hpp"
#include "flash_dialog.hpp"
#include "gui_fixture.hpp"
#include "log_panel.hpp"

using namespace ballplate;
using namespace ballplate::gui;
using namespace ballplate::gui::testing_support;

class GuiSafetyTest : public WindowTest {
    Q_OBJECT

  private slots:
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
        // The Log panel has it, from the supervisor, with the reason.
        QVERIFY2(spinUntil(
                     [&] {
                         const QString log = window->logPanel()->text();
                         return log.contains("warning safety: STOP for control loop") &&
                                log.contains("(stopped by the operator (E-stop)): ");
                     },
                     5.0),
                 qPrintable(window->logPanel()->text()));
        QCOMPARE(window->modeSelector()->shown(), QString("Stopped"));
        // Level is commanded at once. The servos then stop short of it by up to half their dead
        // band, half a PWM step and half their gear play (2.5 µs, 2.4 µs at 11.1 µs per degree,
        // and 0.25°: 0.7° of horn); the worst pattern of those (one horn against the other two)
        // tilts this plate 1.26° per degree of horn, so up to about 0.9°. The wait is on loop time.
        QVERIFY(spinUntil(
            [&] { return last->commandTilt.alphaRad == 0.0 && last->commandTilt.betaRad == 0.0; },
            5.0));
        const double levelCommandedAtS = last->timeS;
        QVERIFY(spinUntil([&] { return last->timeS > levelCommandedAtS + 1.0; }, 30.0));
        const double restingTiltDeg = pipeline::testing_support::tiltDeg(last->twinPlateTilt);
        QVERIFY2(restingTiltDeg < 0.95,
                 qPrintable(QString("the plate rests at %1°").arg(restingTiltDeg)));
        // The stop is in the Tools menu too, and its toolbar cannot be hidden.
        auto* stop = window->findChild<QAction*>("stopAction");
        QVERIFY(stop && !stop->associatedWidgets().isEmpty());
        QVERIFY(!window->findChild<QToolBar*>("safety")->toggleViewAction()->isVisible());
        window->findChild<QAction*>("clearFaultAction")->trigger();
        QVERIFY(spinUntil([&] { return !last->stopped && window->faultText().isEmpty(); }, 5.0));
        QCOMPARE(window->modeText(), QString("mode: Level"));
        QVERIFY(window->modeSelector()->choose("Balance"));
        QVERIFY(spinUntil([&] { return last->mode == pipeline::LoopMode::Balance; }, 5.0));
    }

    // One mode control, always what the loop runs: Level, Manual and Balance each take one
    // click; leaving Balance says the ball is free; a stop shows Stopped until cleared, and
    // after a wizard closed on a stop (which restores Balance in the settings) the plate is
    // shown level, as the loop holds it, and one click on Manual jogs it. No empty banner.
    void theModeSelectorShowsWhatTheLoopRuns() {
        auto window = open(2.0);
        SnapshotPtr last;
        keepLatest(*window, last);
        ModeSelector* modes = window->modeSelector();
        auto* banner = window->findChild<QLabel*>("faultBanner");
        bool bannerWithoutText = false;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr) {
            QTimer::singleShot(0, [&] {  // after the window has shown this snapshot
                bannerWithoutText = bannerWithoutText ||
                                    (banner->isVisible() && banner->text().trimmed().isEmpty());
            });
        });
        const auto runs = [&](pipeline::LoopMode mode, const char* shown) {
            return spinUntil([&] { return last && last->mode == mode && modes->shown() == shown; },
                             5.0);
        };
        QVERIFY(runs(pipeline::LoopMode::Balance, "Balance"));
        QVERIFY(spinUntil([&] { return last->ballFound; }, 5.0));
        QVERIFY(!banner->isVisible());

        QVERIFY(modes->choose("Level"));
        QVERIFY2(window->lastMessage().contains("nothing holds the ball"),
                 qPrintable(window->lastMessage()));
        QVERIFY(runs(pipeline::LoopMode::Level, "Level"));
        QVERIFY(modes->choose("Manual"));
        QVERIFY(runs(pipeline::LoopMode::Manual, "Manual"));
        QVERIFY(modes->choose("Balance"));
        QVERIFY(runs(pipeline::LoopMode::Balance, "Balance"));
        QVERIFY(!banner->isVisible());

        // A stop while the wizard is open; the wizard closes.
        CalibrationWizard* wizard = window->openCalibrationWizard();
        QVERIFY(runs(pipeline::LoopMode::Level, "Level"));
        window->emergencyStop();
        QVERIFY(spinUntil([&] { return last->stopped && modes->shown() == "Stopped"; }, 5.0));
        QVERIFY(spinUntil([&] { return banner->isVisible() && banner->text().contains("E-stop"); },
                          5.0));
        wizard->reject();
        QVERIFY(spinUntil([&] { return !wizard->isVisible(); }, 5.0));
        QCOMPARE(window->host().settings().mode, pipeline::LoopMode::Balance);
        QTest::qWait(200);
        QCOMPARE(modes->shown(), QString("Stopped"));
        QVERIFY2(!modes->choose("Balance"), "Balance chosen through a latched stop");
        QVERIFY(!modes->choose("Manual"));
        QVERIFY(!child<QSlider>(window->manualPanel(), "alphaSlider")->isEnabled());

        window->findChild<QAction*>("clearFaultAction")->trigger();
        // Cleared: held level whatever the settings say, and shown so.
        QVERIFY(spinUntil(
            [&] { return last->arming == safety::Arming::Disarmed && modes->shown() == "Level"; },
            5.0));
        QTest::qWait(200);
        QCOMPARE(last->mode, pipeline::LoopMode::Level);
        QCOMPARE(modes->shown(), QString("Level"));
        QVERIFY2(window->faultText().contains("choose Manual or Balance"),
                 qPrintable(window->faultText()));
        QVERIFY(child<QSlider>(window->manualPanel(), "alphaSlider")->isEnabled());
        QVERIFY(modes->choose("Manual"));
        QVERIFY(runs(pipeline::LoopMode::Manual, "Manual"));
        QVERIFY(window->manualPanel()->requestTilt(3.0, 0.0));
        QVERIFY(spinUntil(
            [&] { return std::abs(radToDeg(last->commandTilt.alphaRad) - 3.0) < 0.05; }, 5.0));
        // Tools → Level the plate is the selector's Level.
        QVERIFY(modes->choose("Balance"));
        QVERIFY(runs(pipeline::LoopMode::Balance, "Balance"));
        window->controlPanel()->dropBall();  // the last one may have rolled off
        QVERIFY(spinUntil([&] { return last->ballFound && last->twinBallOnPlate; }, 5.0));
        QAction* levelThePlate = nullptr;
        for (QAction* a : window->findChildren<QAction*>())
            if (a->text() == "&Level the plate")
                levelThePlate = a;
        QVERIFY(levelThePlate);
        levelThePlate->trigger();
        QVERIFY2(window->lastMessage().contains("nothing holds the ball"),
                 qPrintable(window->lastMessage()));
        QVERIFY(runs(pipeline::LoopMode::Level, "Level"));
        QVERIFY2(!bannerWithoutText, "an empty banner was shown");
    }

    // No dialog blocks STOP. With a file dialog (waited on, as exec() waits) or a message box
    // open, a click on the STOP button stops the plate, and a click anywhere else in the window
    // does nothing, as modality would have it. The clicks go in as the window system delivers
    // them, where Qt drops a click on a window that a modal dialog blocks.
    void theStopButtonStaysLiveBesideEveryDialog() {
        auto window = open(2.0);
        SnapshotPtr last;
        keepLatest(*window, last);
        QVERIFY(spinUntil([&] { return last != nullptr; }, 10.0));
        auto* stopButton = window->findChild<QToolButton*>("stopButton");
        // The mode selector's Level: a click that goes through turns the controller off.
        QWidget* levelButton = window->findChild<QToolBar*>("safety")->widgetForAction(
            window->findChild<QAction*>("modeLevel"));
        QVERIFY(stopButton && levelButton);
        QVERIFY(bringToFront(window->controlPanel()));
        const auto balancing = [&] {
            return window->host().settings().mode == pipeline::LoopMode::Balance;
        };
        const auto rearm = [&] {
            window->findChild<QAction*>("clearFaultAction")->trigger();
            QVERIFY(spinUntil([&] { return !last->stopped; }, 5.0));
            QVERIFY(window->modeSelector()->choose("Balance"));
            QVERIFY(spinUntil([&] { return balancing(); }, 5.0));
        };
        const auto clickAsTheWindowSystemDoes = [](QWidget* widget) {
            QWidget* top = widget->window();
            QTest::mouseClick(top->windowHandle(), Qt::LeftButton, Qt::NoModifier,
                              widget->mapTo(top, widget->rect().center()));
        };
        QVERIFY(balancing());
        const auto visible = []<typename Dialog>(Dialog*) -> Dialog* {
            for (QWidget* w : QApplication::topLevelWidgets()) {
                if (auto* d = qobject_cast<Dialog*>(w); d && d->isVisible())
                    return d;
            }
            return nullptr;
        };

        // File → Open profile: its action returns only when the dialog closes, so the checks
        // run from a timer inside the dialog's wait.
        QAction* openProfile = nullptr;
        for (QAction* a : window->findChildren<QAction*>())
            if (a->text() == "&Open profile…")
                openProfile = a;
        QVERIFY(openProfile);
        bool clicked = false, otherClickIgnored = false, stoppedBesideTheFileDialog = false;
        QElapsedTimer waited;
        waited.start();
        QTimer driver;
        connect(&driver, &QTimer::timeout, [&] {
            QFileDialog* files = visible(static_cast<QFileDialog*>(nullptr));
            if (!files)
                return;
            if (!clicked) {
                clicked = true;
                clickAsTheWindowSystemDoes(levelButton);  // would turn the controller off
                otherClickIgnored = balancing();
                clickAsTheWindowSystemDoes(stopButton);
            }
            stoppedBesideTheFileDialog = last->stopped;
            if (stoppedBesideTheFileDialog || waited.elapsed() > 10000 * testing::timeScale())
                files->reject();
        });
        driver.start(20);
        openProfile->trigger();
        driver.stop();
        QVERIFY2(otherClickIgnored, "a click on the window went through beside the file dialog");
        QVERIFY2(stoppedBesideTheFileDialog, "STOP could not be clicked beside the file dialog");
        QVERIFY(!balancing());
        QVERIFY(!visible(static_cast<QFileDialog*>(nullptr)));
        rearm();

        // A message box shown without waiting (Help → Stopping keys, as every warning is).
        window->findChild<QAction*>("stopKeysAction")->trigger();
        QMessageBox* help = visible(static_cast<QMessageBox*>(nullptr));
        QVERIFY(help);
        clickAsTheWindowSystemDoes(levelButton);
        QVERIFY2(balancing(), "a click on the window went through beside the message box");
        clickAsTheWindowSystemDoes(stopButton);
        QVERIFY(spinUntil([&] { return last->stopped; }, 5.0));
        QVERIFY(help->isVisible());  // the box stays for the operator to read
        help->close();
        rearm();
        // With no dialog open, the window takes clicks again.
        QVERIFY(spinUntil([&] { return !visible(static_cast<QMessageBox*>(nullptr)); }, 5.0));
        clickAsTheWindowSystemDoes(levelButton);
        QVERIFY(!balancing());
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

    // A value typed beyond a field's range is cut to it and says so, never silently dropped to a
    // digit ("25" where 20° is the most would otherwise become 2°); a value applied is
    // acknowledged; nothing the field did not change is.
    void aValueCutToItsRangeSaysSoAndAnAppliedOneIsAcknowledged() {
        auto window = open();
        window->activateWindow();
        auto* kp = child<QDoubleSpinBox>(window->controlPanel(), "kpX");
        kp->setFocus();
        kp->selectAll();
        QTest::keyClicks(kp, "2.5");
        QTest::keyClick(kp, Qt::Key_Return);
        QVERIFY2(spinUntil([&] { return window->lastMessage() == "applied: 2.500"; }, 2.0),
                 qPrintable(window->lastMessage()));
        QCOMPARE(window->host().settings().gains.x.kpDegPerCm(), 2.5);

        auto* limit = child<QDoubleSpinBox>(window->controlPanel(), "tiltLimit");
        const double most = limit->maximum();
        limit->setFocus();
        limit->selectAll();
        QTest::keyClicks(limit, "10");
        QTest::keyClick(limit, Qt::Key_Return);
        QVERIFY2(spinUntil([&] { return window->lastMessage() == "applied: 10.0°"; }, 2.0),
                 qPrintable(window->lastMessage()));
        limit->selectAll();
        QTest::keyClicks(limit, QString::number(most + 5, 'f', 0));
        QTest::qWait(50);
        QTest::keyClick(limit, Qt::Key_Return);
        const QString said = QString("%1: the most is %2; applied: %2°")
                                 .arg(most + 5, 0, 'f', 0)
                                 .arg(most, 0, 'f', 1);
        QVERIFY2(spinUntil([&] { return window->lastMessage() == said; }, 2.0),
                 qPrintable(window->lastMessage() + " (expected " + said + ")"));
        QCOMPARE(limit->value(), most);

        // Enter on a field left as it was says nothing new.
        kp->setFocus();
        QTest::keyClick(kp, Qt::Key_Return);
        QTest::qWait(100);
        QCOMPARE(window->lastMessage(), said);
    }

    // The mouse wheel over a combo box without focus scrolls the panel, and changes nothing.
    void theWheelChangesNothingWithoutFocus() {
        auto window = open();
        auto* path = child<QComboBox>(window->controlPanel(), "pathKind");
        auto* tilt = child<QDoubleSpinBox>(window->controlPanel(), "tiltLimit");
        window->activateWindow();
        child<QCheckBox>(window->controlPanel(), "plainSteps")->setFocus();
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
        // Carries on: more ticks come, waited for as events, not for a fixed half second.
        const auto ticks = window->host().loopTicks();
        QVERIFY(spinUntil([&] { return window->host().loopTicks() > ticks + 5; }, 10.0));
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

    // The flash dialog with no port says so, instead of a Flash that does nothing, and offers
    // Refresh, which lists the ports there are (none on a machine without an Uno).
    void theFlashDialogWithNoPortSaysSoAndOffersRefresh() {
        auto window = open();
        FlashDialog* dialog = window->openFlashDialog();
        auto* port = child<QComboBox>(dialog, "flashPort");
        auto* status = child<QLabel>(dialog, "flashStatus");
        const auto ports = link::listSerialPorts();
        QCOMPARE(port->count(), static_cast<int>(ports.size()));
        if (ports.empty())
            QVERIFY2(status->text().contains("No serial port found"), qPrintable(status->text()));
        port->setEditText(QString());
        child<QPushButton>(dialog, "flashButton")->click();
        QVERIFY(!dialog->busy());
        const QString said = status->text();
        QVERIFY2(said.contains(ports.empty() ? "No serial port to flash" : "Choose the Uno's port"),
                 qPrintable(said));
        port->setEditText("/dev/ttyACM-typed");
        child<QPushButton>(dialog, "flashRefresh")->click();
        QCOMPARE(port->count(), static_cast<int>(ports.size()));
        if (ports.empty())  // what was typed stays for the operator
            QCOMPARE(port->currentText(), QString("/dev/ttyACM-typed"));
        dialog->close();
    }

    // Closing levels the plate, stops the loop and saves the session.
    void closingLevelsThePlate() {
        auto window = open();
        QVERIFY(window->modeSelector()->choose("Manual"));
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

    // Safety rule 10, the stop keys: Esc stops with a menu open (and closes it); Space types in
    // a text field and presses a dialog's button instead of stopping; the rule is in STOP's
    // tooltip and under Help.
    void stopKeysFollowTheRule() {
        auto window = open(2.0);
        SnapshotPtr last;
        keepLatest(*window, last);
        QVERIFY(spinUntil([&] { return last != nullptr; }, 10.0));
        const auto balancing = [&] {
            return window->host().settings().mode == pipeline::LoopMode::Balance;
        };
        QVERIFY(balancing());
        window->activateWindow();

        // Space in a text field types a space ("my gains.json" stays "my gains.json").
        auto* path = child<QLineEdit>(window->sourcePanel(), "calibrationPath");
        QVERIFY(bringToFront(window->sourcePanel()));
        path->setFocus();
        path->setText("my");
        QTest::keyClick(path, Qt::Key_Space);
        QTest::keyClicks(path, "gains.json");
        QCOMPARE(path->text(), QString("my gains.json"));
        QVERIFY2(balancing(), "Space in a text field stopped the plate");

        // Space on a message box's button presses it.
        auto* box = new QMessageBox(QMessageBox::Warning, "Warning", "Something to read",
                                    QMessageBox::Ok, window.get());
        box->setAttribute(Qt::WA_DeleteOnClose);
        bool pressed = false;
        connect(box, &QMessageBox::finished, [&] { pressed = true; });
        box->open();
        QVERIFY(QTest::qWaitForWindowExposed(box));
        box->button(QMessageBox::Ok)->setFocus();
        QTest::keyClick(box->button(QMessageBox::Ok), Qt::Key_Space);
        QVERIFY(spinUntil([&] { return pressed; }, 2.0));
        QVERIFY2(balancing(), "Space on a dialog's button stopped the plate");

        // Esc with a menu open stops the plate and closes the menu.
        QMenu* file = window->menuBar()->actions().first()->menu();
        QVERIFY(file);
        file->popup(window->mapToGlobal(QPoint(10, 10)));
        QVERIFY(spinUntil([&] { return file->isVisible(); }, 2.0));
        QTest::keyClick(file, Qt::Key_Escape);
        QVERIFY2(!balancing(), "Esc with a menu open did not stop the plate");
        QVERIFY(spinUntil([&] { return !file->isVisible(); }, 2.0));
        QVERIFY(spinUntil([&] { return last->stopped && !last->fault.empty(); }, 5.0));

        // The rule is written where the operator looks for it.
        const QString tip = window->findChild<QAction*>("stopAction")->toolTip();
        QVERIFY(tip.contains("Esc always") && tip.contains("text field"));
        window->findChild<QAction*>("stopKeysAction")->trigger();
        auto* help = window->findChild<QMessageBox*>("stopKeysHelp");
        QVERIFY(help && help->text().contains("Space: unless a text field"));
        help->close();
    }

    // Help says the keys (stopping, jogging, files), opens the manual, and About names this
    // build, the firmware it ships and that firmware's protocol.
    void helpSaysTheKeysTheManualAndTheVersion() {
        auto window = open(2.0);
        window->findChild<QAction*>("shortcutsAction")->trigger();
        auto* keys = window->findChild<QMessageBox*>("shortcutsHelp");
        QVERIFY(keys);
        for (const char* said :
             {"Esc: always", "arrow keys tilt the plate", "Home levels it", "Ctrl+O", "on Enter"})
            QVERIFY2(keys->text().contains(said), said);
        keys->close();
        window->findChild<QAction*>("aboutAction")->trigger();
        auto* about = window->findChild<QMessageBox*>("aboutBox");
        QVERIFY(about);
        QVERIFY2(about->text().contains(
                     QString("ballplate %1").arg(QString::fromStdString(common::appVersion()))),
                 qPrintable(about->text()));
        QVERIFY(
            about->text().contains(QString("Firmware %1, serial protocol %2")
                                       .arg(QString::fromStdString(link::shippedFirmwareVersion()))
                                       .arg(link::shippedProtocolVersion())));
        about->close();
        // From the build tree the manual is the source tree's README.
        QCOMPARE(QString::fromStdString(config::findManual()),
                 QString::fromStdString(ballplate::testing::sourcePath("README.md")));
        QVERIFY(window->findChild<QAction*>("manualAction"));
    }
};

QTEST_MAIN(GuiSafetyTest)
#include "gui_safety_test.moc"
