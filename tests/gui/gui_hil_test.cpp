// The operator's window driving the real firmware on a simulated Uno over a pty.
#include <fcntl.h>
#include <unistd.h>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <set>

#include "../pipeline/loop_fixture.hpp"
#include "../test_paths.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/link/firmware_link.hpp"
#include "commission_dialog.hpp"
#include "control_panel.hpp"
#include "flash_dialog.hpp"
#include "gui_fixture.hpp"
#include "main_window.hpp"
#include "manual_panel.hpp"
#include "plate_on_the_uno.hpp"
#include "simulated_uno.hpp"
#include "source_panel.hpp"
#include "tuning_panel.hpp"

using namespace ballplate;
using namespace ballplate::gui;
using namespace ballplate::gui::testing_support;

namespace {

constexpr double kTickUs = 1e6 * 122 / 25e6;

// Runs the window's event loop until `done`, for at most `limitS` of the simulated Uno's own
// time (which slows down with the machine, as the firmware does).
template <typename Done>
bool spinOnUno(hil::SimulatedUno& uno, double limitS, Done done) {
    const double until = uno.timeS() + limitS;
    while (!done() && uno.timeS() < until)
        QTest::qWait(5);
    return done();
}

}  // namespace

class GuiHilTest : public QObject {
    Q_OBJECT
  private slots:
    void initTestCase() { useOwnConfigFolder(); }

    // Connect from the source panel: the loop drives the firmware (and the twin it watches),
    // the panel shows the firmware and the link; disconnecting levels the real plate.
    void connectsDrivesAndDisconnects() {
        hil::SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
        const auto rig = pipeline::testing_support::shippedRig();
        QTemporaryDir dir;
        const auto opened = openWindow(dir);
        MainWindow& window = *opened;
        SnapshotPtr last;
        keepLatest(window, last);
        const std::string port = uno.portPath();
        window.sourcePanel()->connectSerial(QString::fromStdString(port));
        QVERIFY(
            spinUntil([&] { return last && last->rigName == port && last->link.connected; }, 15.0));
        // The shipped gains do not suit every rig: connected with them, the window offers the
        // tuner, without blocking anything; Open Tuning shows the Tuning panel.
        QMessageBox* offer = nullptr;
        QVERIFY(spinUntil(
            [&] { return (offer = window.findChild<QMessageBox*>("tunerOffer")) != nullptr; },
            3.0));
        QVERIFY(offer->text().contains("shipped gains"));
        QCOMPARE(offer->windowModality(), Qt::NonModal);
        auto* tuningDock = window.findChild<QDockWidget*>("tuning");
        tuningDock->close();  // closed by the operator earlier: Open Tuning shows it again
        QVERIFY(spinUntil([&] { return !window.tuningPanel()->isVisible(); }, 2.0));
        offer->findChild<QPushButton*>("tunerOfferYes")->click();
        QVERIFY(spinUntil([&] { return window.tuningPanel()->isVisible(); }, 2.0));
        QVERIFY(spinUntil([&] { return !window.findChild<QMessageBox*>("tunerOffer"); }, 2.0));
        QVERIFY(spinUntil(
            [&] {
                return window.sourcePanel()->findChild<QLabel*>("firmwareVersion")->text() ==
                       QString::fromStdString(link::shippedFirmwareVersion());
            },
            2.0));

        // The twin's camera never drives a real plate: connected, it stays disarmed on the twin.
        window.host().changeSettings([](pipeline::LoopSettings& s) {
            s.mode = pipeline::LoopMode::Manual;
            s.manualTilt = {degToRad(5.0), degToRad(-3.0)};
        });
        QVERIFY(spinUntil([&] { return last->arming == safety::Arming::Disarmed; }, 3.0));
        QTest::qWait(300);
        QVERIFY(last->armingReason.find("live camera") != std::string::npos ||
                last->armingReason.find("connected") != std::string::npos);
        QCOMPARE(last->mode, pipeline::LoopMode::Level);
        // The twin's ball is not the operator's to push while a real rig is attached.
        QVERIFY(bringToFront(window.controlPanel()));
        auto* twinGroup = window.controlPanel()->findChild<QWidget*>("twinGroup");
        QVERIFY(twinGroup);
        QVERIFY(spinUntil([&] { return !twinGroup->isEnabled(); }, 3.0));
        // A camera watching the plate the Uno's servos move: the live source a real rig needs.
        // Made here, as the window opens a camera off the loop's thread: built on it, the loop
        // would stall past the firmware's watchdog on a busy machine.
        auto camera = std::make_shared<std::unique_ptr<hil::PlateOnTheUno>>(
            std::make_unique<hil::PlateOnTheUno>(uno, rig, twin::TwinParams{},
                                                 pipeline::testing_support::shippedAssets()));
        window.host().post([camera](pipeline::ControlLoop& loop) {
            const vision::LevelReference level = (*camera)->levelReference();
            loop.setFeed(std::move(*camera));
            loop.setLevelReference(level);
        });
        QVERIFY(spinUntil([&] { return last->feedKind == pipeline::FeedKind::Camera; }, 5.0));
        QTest::qWait(300);
        QCOMPARE(last->mode, pipeline::LoopMode::Level);  // Manual left on does not arm by itself
        window.host().changeSettings(
            [](pipeline::LoopSettings& s) { s.mode = pipeline::LoopMode::Level; });
        QVERIFY(spinUntil([&] { return last->arming == safety::Arming::Level; }, 3.0));
        window.host().changeSettings([](pipeline::LoopSettings& s) {
            s.mode = pipeline::LoopMode::Manual;
            s.manualTilt = {degToRad(5.0), degToRad(-3.0)};
        });
        // 1.5 s of the Uno's time (a busy machine slows it and the camera watching it alike),
        // and until the camera sees the plate there.
        spinOnUno(uno, 1.5, [] { return false; });
        QVERIFY(spinUntil(
            [&] {
                return last->measuredTiltValid &&
                       std::abs(radToDeg(last->measuredTilt.alphaRad) - 5.0) < 0.5;
            },
            10.0));
        QVERIFY(last->link.connected);
        QCOMPARE(last->link.alarm, 0);
        for (int leg = 0; leg < 3; ++leg) {
            const int channel = rig.servoMap().calibration(leg).channel;
            QVERIFY2(std::abs(uno.pca().pulseUs(channel) - last->pulsesUs[leg]) < kTickUs,
                     qPrintable(QString("servo %1: firmware %2 µs, loop %3 µs")
                                    .arg(leg + 1)
                                    .arg(uno.pca().pulseUs(channel))
                                    .arg(last->pulsesUs[leg])));
        }
        // The camera sees the plate where the firmware's pulses put it.
        QVERIFY(last->measuredTiltValid);
        QVERIFY2(std::abs(radToDeg(last->measuredTilt.alphaRad) - 5.0) < 0.5,
                 qPrintable(QString("alpha %1 deg").arg(radToDeg(last->measuredTilt.alphaRad))));
        QVERIFY(last->link.roundTripS > 0.0 && last->link.roundTripS < 0.1);

        // The firmware agrees with the rig file, so nothing is offered to write.
        QVERIFY(last->link.settingsMismatch.empty());
        QVERIFY(!window.findChild<QMessageBox*>("firmwareSettingsQuestion"));

        // A stop byte from somewhere else on the wire (an e-stop box) raises the firmware's
        // alarm: the panel and the banner show it, the controller settings go to Level, and
        // Clear ends it; the plate moves again only when the operator asks.
        {
            const int wire = ::open(port.c_str(), O_WRONLY | O_NOCTTY);
            QVERIFY(wire >= 0);
            const char stop = 0x18;
            QCOMPARE(::write(wire, &stop, 1), ssize_t(1));
            ::close(wire);
        }
        auto* clear = window.sourcePanel()->findChild<QPushButton*>("clearAlarm");
        QVERIFY(spinUntil([&] { return last->link.alarm == 2 && clear->isEnabled(); }, 5.0));
        QVERIFY(window.sourcePanel()->findChild<QLabel*>("alarmState")->text().contains("2"));
        QVERIFY(spinUntil([&] { return window.faultText().startsWith("ALARM 2"); }, 2.0));
        QCOMPARE(window.modeText(), QString("mode: Alarm"));
        // The loop raises the alarm as its fault on its next tick; the window then goes to Level.
        QVERIFY(spinUntil(
            [&] { return window.host().settings().mode == pipeline::LoopMode::Level; }, 3.0));
        QTest::mouseClick(clear, Qt::LeftButton);
        QVERIFY(spinUntil([&] { return last->link.alarm == 0 && !clear->isEnabled(); }, 5.0));
        QVERIFY(spinUntil([&] { return window.faultText().isEmpty(); }, 2.0));
        const int channel0 = rig.servoMap().calibration(0).channel;
        const auto level = rig.reachableTilt().solve({});
        QVERIFY(level.ok());
        const double levelUs = rig.servoMap().pulseUsFor(0, level.value().servoRad[0]).value();
        QVERIFY(std::abs(uno.pca().pulseUs(channel0) - levelUs) < 2 * kTickUs);
        window.host().changeSettings([](pipeline::LoopSettings& s) {
            s.mode = pipeline::LoopMode::Manual;
            s.manualTilt = {degToRad(5.0), degToRad(-3.0)};
        });
        QVERIFY(spinOnUno(uno, 3.0,
                          [&] { return std::abs(uno.pca().pulseUs(channel0) - levelUs) > 30; }));

        // The E-stop by key, with a gain spin box holding the focus (Space would step it):
        // the stop byte is on the wire within 20 ms of simulated time, the banner shows it.
        auto* kp = window.controlPanel()->findChild<QDoubleSpinBox*>("kpX");
        const double kpBefore = kp->value();
        window.activateWindow();
        kp->setFocus();
        const auto earlierStop = uno.stopByteCycle();
        const double pressedAt = uno.timeS();
        QTest::keyClick(kp, Qt::Key_Space);
        // Waited for on the Uno's clock: on a busy machine its simulated time runs slower than
        // the wall's, and the 20 ms asked are of its time.
        QVERIFY(spinOnUno(uno, 0.5, [&] { return uno.stopByteCycle() != earlierStop; }));
        const double wireMs = 1000.0 * (uno.stopByteCycle() / 16e6 - pressedAt);
        qInfo("key press to stop byte in the Uno's UART: %.1f ms of simulated time", wireMs);
        QVERIFY2(wireMs < 20.0, qPrintable(QString("%1 ms").arg(wireMs)));
        QCOMPARE(kp->value(), kpBefore);
        QVERIFY(spinUntil([&] { return last->link.alarm == 2 && last->stopped; }, 3.0));
        QVERIFY(window.faultText().contains("ALARM 2"));
        QVERIFY(spinOnUno(uno, 1.0, [&] {  // easing back to level at about 1000 µs/s
            return std::abs(uno.pca().pulseUs(channel0) - levelUs) < 30;
        }));
        QTest::mouseClick(clear, Qt::LeftButton);
        QVERIFY(spinUntil([&] { return last->link.alarm == 0 && !last->stopped; }, 5.0));
        window.host().changeSettings([](pipeline::LoopSettings& s) {
            s.mode = pipeline::LoopMode::Manual;
            s.manualTilt = {degToRad(5.0), degToRad(-3.0)};
        });
        QVERIFY(spinOnUno(uno, 3.0,
                          [&] { return std::abs(uno.pca().pulseUs(channel0) - levelUs) > 30; }));
        QTest::qWait(300);
        const double tiltedUs = last->pulsesUs[0];
        // Once a connection: the alarms and stops above asked nothing again.
        QVERIFY(!window.findChild<QMessageBox*>("tunerOffer"));
        window.sourcePanel()->disconnectSerial();
        QVERIFY(spinUntil([&] { return last && last->rigKind != rig::RigKind::Serial; }, 5.0));
        QTest::qWait(500);  // LEVEL eases the servos at about 1000 µs/s
        // The firmware's neutral is the rig file's level pose.
        const double nowUs = uno.pca().pulseUs(rig.servoMap().calibration(0).channel);
        QVERIFY2(std::abs(nowUs - levelUs) < 2 * kTickUs && std::abs(tiltedUs - levelUs) > 30,
                 qPrintable(QString("servo 1 at %1 µs, level %2 µs, was %3 µs")
                                .arg(nowUs)
                                .arg(levelUs)
                                .arg(tiltedUs)));
        window.close();
    }

    // A firmware whose neutral pulse was changed by hand: on connecting, the window lists the
    // difference and offers to write the rig file's values; agreeing makes them match.
    void offersToWriteTheRigFilesSettings() {
        hil::SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
        {
            link::FirmwareLink bench(uno.portPath());
            QVERIFY(bench.request("PUT neu1 1100").ok);
            QVERIFY(bench.request("SAVE", std::chrono::milliseconds(500)).ok);
        }
        QTemporaryDir dir;
        const auto opened = openWindow(dir);
        MainWindow& window = *opened;
        SnapshotPtr last;
        keepLatest(window, last);
        // Gains of the operator's own (tuned, loaded): the tuner is not offered.
        window.host().changeSettings([](pipeline::LoopSettings& s) {
            s.gains.x = s.gains.y = control::PidGains::fromOperatorUnits(1.6, 0.0, 0.8, 0.02);
        });
        window.sourcePanel()->connectSerial(QString::fromStdString(uno.portPath()));
        QMessageBox* question = nullptr;
        QVERIFY(spinUntil(
            [&] {
                question = window.findChild<QMessageBox*>("firmwareSettingsQuestion");
                return question != nullptr;
            },
            15.0));
        QVERIFY2(question->text().contains("neu1: firmware 1100, rig file 1086"),
                 qPrintable(question->text()));
        QVERIFY(!window.findChild<QMessageBox*>("tunerOffer"));
        question->button(QMessageBox::Yes)->click();
        QVERIFY(spinUntil(
            [&] { return last && last->link.connected && last->link.settingsMismatch.empty(); },
            10.0));
        window.close();
        link::FirmwareLink check(uno.portPath());
        const link::Reply neutral = check.request("GET neu1");
        QVERIFY(neutral.ok && neutral.payload.find("1086") != std::string::npos);
    }

    // Tools → Flash firmware: refused on the loop's own port; once disconnected, avrdude
    // uploads through the Uno's bootloader with the bar moving, and the new version is shown.
    // Commissioning the real rig from the window refuses while the window's loop holds the
    // serial rig, whose port the commissioning would open itself.
    void commissioningRefusesTheLoopsOwnRig() {
        hil::SimulatedUno uno(BALLPLATE_FIRMWARE_ELF);
        QTemporaryDir dir;
        const auto opened = openWindow(dir);
        MainWindow& window = *opened;
        SnapshotPtr last;
        keepLatest(window, last);
        window.sourcePanel()->connectSerial(QString::fromStdString(uno.portPath()));
        QVERIFY(spinUntil(
            [&] { return last && last->rigName == uno.portPath() && last->link.connected; }, 15.0));
        CommissionDialog* dialog = window.openCommissionDialog();
        dialog->useRealRig(true);
        const QString refusal = dialog->start();
        QVERIFY2(refusal.contains("held by the control loop: switch the window to the digital "
                                  "twin and disconnect it"),
                 qPrintable(refusal));
        QVERIFY(!dialog->busy());
        QVERIFY(last->link.connected);  // the loop's connection is left as it was
        window.close();
    }

    void flashesWithProgressOffTheLoopsPort() {
        hil::SimulatedUno uno(BALLPLATE_FIRMWARE_ELF, BALLPLATE_OPTIBOOT_HEX);
        QTemporaryDir dir;
        const auto opened = openWindow(dir);
        MainWindow& window = *opened;
        SnapshotPtr last;
        keepLatest(window, last);
        const QString port = QString::fromStdString(uno.portPath());
        window.sourcePanel()->connectSerial(port);
        QVERIFY(spinUntil(
            [&] { return last && last->rigName == uno.portPath() && last->link.connected; }, 15.0));
        FlashDialog* dialog = window.openFlashDialog();
        const QString refusal = dialog->startFlash(port);
        QVERIFY2(refusal.contains("held by the control loop: disconnect it"), qPrintable(refusal));
        QVERIFY(!dialog->busy());

        window.sourcePanel()->disconnectSerial();
        QVERIFY(spinUntil([&] { return last->rigName == "digital twin"; }, 5.0));
        dialog->setSyncAttempts(2);
        uno.reset();  // what avrdude's DTR pulse does to a real Uno
        QVERIFY2(dialog->startFlash(port).isEmpty(), qPrintable(dialog->outcome()));
        std::set<int> seen;
        bool ended = false;
        QObject::connect(dialog, &FlashDialog::flashed, [&] { ended = true; });
        const double until = uno.timeS() + 60.0;  // the upload takes about 4 s of Uno time
        while (!ended && uno.timeS() < until) {
            seen.insert(dialog->progressPercent());
            QTest::qWait(10);
        }
        QVERIFY2(ended, "flashing did not end");
        QVERIFY2(dialog->outcome().startsWith(
                     "Flashed firmware " + QString::fromStdString(link::shippedFirmwareVersion())),
                 qPrintable(dialog->outcome()));
        QCOMPARE(dialog->progressPercent(), 100);
        const int between = static_cast<int>(
            std::count_if(seen.begin(), seen.end(), [](int v) { return v > 0 && v < 100; }));
        QVERIFY2(between >= 5, qPrintable(QString("%1 distinct values in between").arg(between)));
        QVERIFY(window.lastMessage().startsWith("Flashed firmware"));
        window.close();
    }
};

QTEST_MAIN(GuiHilTest)
#include "gui_hil_test.moc"
