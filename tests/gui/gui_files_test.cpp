// The operator's window and its files: profiles, the last session, recordings, a video played back,
// telemetry streamed.
#include <QCheckBox>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QRegularExpression>
#include <QSignalSpy>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/sha256.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/pipeline/recording_info.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "commission_dialog.hpp"
#include "gui_fixture.hpp"

using namespace ballplate;
using namespace ballplate::gui;
using namespace ballplate::gui::testing_support;
using ballplate::pipeline::testing_support::shippedAssets;
using ballplate::pipeline::testing_support::shippedRig;

class GuiFilesTest : public WindowTest {
    Q_OBJECT

  private slots:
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

    void recordsTelemetry() {
        auto window = open();
        const QString csv = dir_.filePath("telemetry.csv");
        QVERIFY(window->startRecording(csv, dir_.filePath("raw.avi")));
        const auto ticksBefore = window->host().loopTicks();
        QVERIFY(spinUntil([&] { return window->host().loopTicks() >= ticksBefore + 40; }, 20.0));
        window->stopRecording();
        const auto ticks = window->host().loopTicks() - ticksBefore;
        // One row per tick while recording: the recorder starts and stops on the loop's thread a
        // tick or a few after it is asked (more on a busy machine), so the rows are counted
        // against the ticks loosely, and checked to have no tick missing between them.
        std::ifstream in(csv.toStdString());
        std::string header;
        std::getline(in, header);
        std::vector<double> times;
        for (std::string line; std::getline(in, line);)
            times.push_back(std::stod(line.substr(0, line.find(','))));
        const long rows = static_cast<long>(times.size());
        QVERIFY2(rows >= 30 && rows <= static_cast<long>(ticks) + 2,
                 qPrintable(QString("%1 rows for %2 ticks").arg(rows).arg(ticks)));
        for (std::size_t i = 1; i < times.size(); ++i)
            QVERIFY2(times[i] > times[i - 1] && times[i] - times[i - 1] < 1.5 / 30.0,  // 30 fps
                     qPrintable(QString("a tick missing after row %1").arg(i)));
        QVERIFY(QFileInfo(dir_.filePath("raw.avi")).size() > 10000);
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

    // Record → Take setpoints from UDP: the loop's setpoint follows the datagrams sent to the
    // address, the status bar says where setpoints come from, and stopping gives the operator's
    // point back.
    void takesSetpointsOverUdp() {
        auto window = open(2.0);
        SnapshotPtr last;
        keepLatest(*window, last);
        QVERIFY(!window->startListening("nowhere:port"));
        QVERIFY(window->lastMessage().contains("port"));
        QVERIFY(window->startListening("127.0.0.1:0"));
        const QRegularExpressionMatch match =
            QRegularExpression("UDP 127\\.0\\.0\\.1:(\\d+)").match(window->lastMessage());
        QVERIFY2(match.hasMatch(), qPrintable(window->lastMessage()));
        const int sender = ::socket(AF_INET, SOCK_DGRAM, 0);
        QVERIFY(sender >= 0);
        sockaddr_in to{};
        to.sin_family = AF_INET;
        to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        to.sin_port = htons(static_cast<uint16_t>(match.captured(1).toInt()));
        const QByteArray datagram = R"({"x_m": 0.03, "y_m": -0.02})";
        auto* label = child<QLabel>(window.get(), "setpointsSource");
        QVERIFY2(spinUntil(
                     [&] {
                         ::sendto(sender, datagram.constData(), datagram.size(), 0,
                                  reinterpret_cast<sockaddr*>(&to), sizeof to);
                         return last && std::abs(last->setpoint.xM - 0.03) < 1e-9 &&
                                std::abs(last->setpoint.yM + 0.02) < 1e-9 &&
                                label->text().contains("setpoints ⇠ UDP 127.0.0.1:");
                     },
                     20.0),
                 qPrintable(label->text()));
        ::close(sender);
        window->stopListening();
        QVERIFY(spinUntil([&] { return label->text().isEmpty() && last->setpointSource.empty(); },
                          20.0));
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

    // A recording says what it came from in a JSON beside it (versions, the rig and its hash,
    // gains, camera, level, source, times, rows); played back with no calibration named, the
    // panel shows that and the loop sees through the camera it was recorded with.
    void aRecordingSaysWhatItCameFromAndPlaysWithItsCamera() {
        auto window = open(1.0);
        const QString csv = dir_.filePath("described.csv");
        const QString video = dir_.filePath("described.avi");
        QVERIFY(window->startRecording(csv, video));
        const auto startTicks = window->host().loopTicks();
        QVERIFY(spinUntil([&] { return window->host().loopTicks() >= startTicks + 40; }, 20.0));
        window->stopRecording();

        const std::string infoPath = dir_.filePath("described.json").toStdString();
        pipeline::RecordingInfo info = pipeline::loadRecordingInfo(infoPath);
        QCOMPARE(QString::fromStdString(info.sourceKind), QString("twin"));
        QCOMPARE(QString::fromStdString(info.csvFile), QString("described.csv"));
        QCOMPARE(QString::fromStdString(info.videoFile), QString("described.avi"));
        QVERIFY(!info.stoppedAt.empty() && info.stoppedAt >= info.startedAt);
        std::ifstream rows(csv.toStdString());
        const long lines = std::count(std::istreambuf_iterator<char>(rows), {}, '\n');
        QCOMPARE(static_cast<long>(info.rows), lines - 1);  // the header is not a row
        QCOMPARE(QString::fromStdString(info.rigSha256),
                 QString::fromStdString(
                     common::sha256Hex(config::rigConfigJson(window->host().rig()).dump())));
        QVERIFY(info.gains == window->host().settings().gains);
        QVERIFY(info.calibration);
        QCOMPARE(info.calibration->cameraMatrix(0, 0), shippedAssets().camera.cameraMatrix(0, 0));
        QVERIFY(info.levelReference);  // the twin's own, where its camera is
        bool logged = false;
        for (const auto& event : common::EventLog::global().recent())
            logged = logged || (event.category == "recording" &&
                                event.message.find("stopped described.csv") == 0);
        QVERIFY(logged);

        // Marked, so the test can tell the recorded camera from the default one.
        info.calibration->date = "as-recorded";
        pipeline::saveRecordingInfo(infoPath, info);
        pipeline::CameraChoice choice;
        choice.source = pipeline::FeedKind::Recording;
        choice.videoPath = video.toStdString();
        window->sourcePanel()->setCameraChoice(choice, QString());
        window->sourcePanel()->applySource();
        QVERIFY(window->sourcePanel()->recordingInfoText().contains("recorded "));
        QVERIFY(window->sourcePanel()->recordingInfoText().contains("calibration it was recorded"));
        int played = 0, asRecorded = 0;
        QObject::connect(&window->host(), &LoopHost::snapshotReady, [&](SnapshotPtr s) {
            if (s->source != choice.videoPath)
                return;
            ++played;
            asRecorded += s->camera && s->camera->date == "as-recorded" && s->plateFound;
        });
        QVERIFY(spinUntil([&] { return played >= 10; }, 20.0));
        QCOMPARE(asRecorded, played);

        // An info file that is not one is said, and the video still plays.
        { std::ofstream(infoPath) << "{\"schema_version\": 1}"; }
        window->sourcePanel()->applySource();
        QVERIFY(window->sourcePanel()->recordingInfoText().contains("unreadable"));
    }

    // Frames with no board in them (a hand over the lens) say why beside "plate ✘"; the reason
    // goes when the plate is back (the frames end and the twin takes over).
    void thePlateCrossSaysWhyThePlateIsNotSeen() {
        auto window = open(1.0);
        const QDir folder(dir_.filePath("blank_frames"));
        QVERIFY(folder.mkpath("."));
        for (int i = 0; i < 30; ++i)
            cv::imwrite(folder.filePath(QString("f%1.png").arg(i, 3, 10, QChar('0'))).toStdString(),
                        cv::Mat(720, 1280, CV_8UC3, cv::Scalar(20, 20, 20)));
        pipeline::CameraChoice choice;
        choice.source = pipeline::FeedKind::Recording;
        choice.videoPath = folder.path().toStdString();
        window->sourcePanel()->setCameraChoice(
            choice,
            QString::fromStdString(ballplate::testing::sourcePath("calib/twin_camera.yml")));
        window->sourcePanel()->applySource();
        auto* plate = child<QLabel>(window.get(), "plateState");
        QVERIFY2(spinUntil([&] { return plate->text() == "plate ✘ no markers"; }, 20.0),
                 qPrintable(plate->text()));
        QVERIFY2(spinUntil([&] { return plate->text() == "plate ✔"; }, 20.0),
                 qPrintable(plate->text()));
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

    // On the real rig the dialog uses the Source panel's port and camera and the captured level:
    // it refuses while the window uses them or one is missing, and a camera that cannot open
    // stops the run before the serial port is touched, writing nothing.
    void commissioningTheRealRigNeedsItFreeAndALevelAndNamesAMissingCamera() {
        RealRigChoice choice;
        CommissionDialog dialog(shippedRig(), shippedAssets(), [&] { return choice; });
        dialog.useRealRig(true);
        choice.port = "/dev/ttyACM0";
        choice.loopHoldsTheCamera = true;
        QVERIFY(dialog.start().contains("switch it to the digital twin"));
        choice.loopHoldsTheCamera = false;
        choice.port.clear();
        QVERIFY(dialog.start().contains("serial port"));
        choice.port = dir_.filePath("no-such-port");
        QVERIFY(dialog.start().contains("This is level"));
        QVERIFY(!dialog.busy());
        choice.level = pipeline::makeTwinFeed(shippedRig(), shippedAssets(), 0.0)->levelReference();
        {
            // The port held by another seat, as the window's loop holds its connection.
            const auto loop =
                safety::Supervisor::global().openOnPort("control loop", choice.port.toStdString());
            const QString refusal = dialog.start();
            QVERIFY2(refusal.contains("held by the control loop") &&
                         refusal.contains("switch the window to the digital twin"),
                     qPrintable(refusal));
            QVERIFY(!dialog.busy());
        }
        choice.camera.source = pipeline::FeedKind::Camera;
        choice.camera.index = 9;  // no camera on this machine has that index
        QSignalSpy ended(&dialog, &CommissionDialog::finished);
        QCOMPARE(dialog.start(), QString());
        QVERIFY(ended.wait(600000));
        QVERIFY(!ended.at(0).at(0).toBool());
        QVERIFY2(dialog.status().contains("camera") && dialog.status().contains("No file written"),
                 qPrintable(dialog.status()));
        QVERIFY(!dialog.report());
        QVERIFY(!child<QPushButton>(&dialog, "commissionWrite")->isEnabled());
    }

    // The window's twin takes a twin parameter file's values (`ballplate gui --twin FILE`), such
    // as the one commissioning writes: here a 60 fps camera, so the loop ticks twice as often
    // per second of twin time as on the default 30 fps twin.
    void theWindowsTwinIsTheTwinFilesRig() {
        pipeline::TwinAssets assets = shippedAssets();
        const QString file = dir_.filePath("sixty.json");
        std::ofstream(file.toStdString())
            << R"({"schema_version": 1, "twin": {"camera_fps": 60, "camera_latency_s": 0.03}})";
        assets.twin = twin::loadTwinParamsFile(file.toStdString());
        auto window = openWindow(dir_, 1.0, assets);
        SnapshotPtr last;
        keepLatest(*window, last);
        QVERIFY(spinUntil([&] { return last && window->host().loopTicks() > 5; }, 20.0));
        const auto ticks0 = window->host().loopTicks();
        const double time0 = last->timeS;
        QVERIFY(spinUntil([&] { return last->timeS > time0 + 1.0; }, 20.0));
        const double rate = (window->host().loopTicks() - ticks0) / (last->timeS - time0);
        QVERIFY2(std::abs(rate - 60.0) < 6.0, qPrintable(QString("%1 ticks per second").arg(rate)));
    }

    // Tools → Commission the rig: the chosen steps run in the background on a twin of a twin
    // file (the window's own loop carries on), the findings are shown, and the rig and twin
    // files are written only when asked and only after a run in which every step ran.
    // The Stop button ends a commissioning run at its next frame: stopped by the operator,
    // nothing to write, the plate commanded level.
    void commissioningStopsOnItsStopButton() {
        auto window = open();
        CommissionDialog* dialog = window->openCommissionDialog();
        auto* stop = child<QPushButton>(dialog, "commissionStop");
        QVERIFY(!stop->isEnabled());
        QSignalSpy ended(dialog, &CommissionDialog::finished);
        QCOMPARE(dialog->start(), QString());
        QVERIFY(stop->isEnabled());
        QVERIFY(spinUntil([&] { return dialog->status().startsWith("Running"); }, 30.0));
        stop->click();
        QVERIFY(ended.wait(120000));  // the run's end, not a time budget
        QVERIFY(!ended.at(0).at(0).toBool());
        QVERIFY2(dialog->status().contains("stopped by the operator"),
                 qPrintable(dialog->status()));
        QVERIFY(!stop->isEnabled());
        QVERIFY(!child<QPushButton>(dialog, "commissionWrite")->isEnabled());
        QVERIFY(dialog->report() && !dialog->report()->succeeded());
    }

    void commissionsATwinAndWritesTheFilesOnlyWhenAsked() {
        auto window = open();
        CommissionDialog* dialog = window->openCommissionDialog();
        const QString hidden = dir_.filePath("hidden.json");
        std::ofstream(hidden.toStdString()) << R"({"schema_version": 1, "twin": {
            "servo_trim_error_deg": [1.0, -0.5, 0.0], "camera_latency_s": 0.08}})";
        child<QLineEdit>(dialog, "commissionTwinFile")->setText(hidden);
        for (const char* off : {"servos", "maps", "ball"})
            child<QCheckBox>(dialog, ("commissionStep_" + std::string(off)).c_str())
                ->setChecked(false);
        QSignalSpy ended(dialog, &CommissionDialog::finished);
        QSignalSpy progressed(dialog, &CommissionDialog::progressed);
        const auto ticksBefore = window->host().loopTicks();
        QCOMPARE(dialog->start(), QString());
        QVERIFY(dialog->busy());
        QVERIFY(ended.wait(600000));  // the run's end, not a time budget
        QVERIFY2(ended.at(0).at(0).toBool(), qPrintable(dialog->status()));
        QVERIFY(window->host().loopTicks() > ticksBefore + 10);  // the loop went on meanwhile
        const auto& report = *dialog->report();
        QVERIFY(report.level && report.timing && !report.maps && !report.ball);
        // The trims found against the twin file's horn errors (their common part, which lifts
        // the plate, is invisible to the camera and left out).
        const double truth[] = {1.0, -0.5, 0.0};
        const double mean = (truth[0] + truth[1] + truth[2]) / 3.0;
        double found[3], foundMean = 0.0;
        for (int leg = 0; leg < 3; ++leg) {
            found[leg] =
                report.after.servos[leg].hornLevelDeg - report.before.servos[leg].hornLevelDeg;
            foundMean += found[leg] / 3.0;
        }
        for (int leg = 0; leg < 3; ++leg)
            QVERIFY2(std::abs((found[leg] - foundMean) - (truth[leg] - mean)) < 0.15,
                     qPrintable(QString("servo %1: %2").arg(leg + 1).arg(found[leg])));
        QVERIFY(std::abs(report.timing->cameraLatencyS - 0.08) < 0.01);
        const QString log = child<QPlainTextEdit>(dialog, "commissionLog")->toPlainText();
        QVERIFY(log.contains("Timing: "));
        // Progress within each step, with the time left from the step's own pace: the level's
        // corrections counted against their most, the timing's ramps one by one.
        QStringList said;
        for (const auto& call : progressed)
            said << call.at(0).toString();
        QVERIFY2(!said.filter(QRegularExpression("^Running step 1 of 2, Level and trims: 1 of "
                                                 "\\d+ done, at most \\d+ s left$"))
                      .isEmpty(),
                 qPrintable(said.join("\n")));
        const QRegularExpression ramp(
            "^Running step 2 of 2, Timing: (\\d+) of (\\d+) done(, about (\\d+) s left)?$");
        std::vector<int> ramps;
        int planned = 0;
        for (const QString& text : said)
            if (const auto m = ramp.match(text); m.hasMatch()) {
                ramps.push_back(m.captured(1).toInt());
                planned = m.captured(2).toInt();
                // Time left is said between the first ramp and the last.
                QCOMPARE(m.captured(4).isEmpty(), ramps.back() == 0 || ramps.back() == planned);
            }
        QCOMPARE(planned, 24);  // a ramp each way per servo, four times
        for (int done = 0; done <= planned; ++done)
            QVERIFY2(std::count(ramps.begin(), ramps.end(), done) == 1,
                     qPrintable(said.join("\n")));
        // Each step's findings as it finishes: the level's before the timing step starts.
        const int levelFound = log.indexOf("Level: "), timingStarts = log.indexOf("timing…");
        QVERIFY2(levelFound >= 0 && timingStarts > levelFound, qPrintable(log));
        // The level's residual is read against the PCA9685 step that bounds it.
        QVERIFY(report.level->pwmStepTiltDeg > 0.05 && report.level->pwmStepTiltDeg < 1.0);
        QVERIFY2(log.contains(QString("after %1 corrections (within the %2° the PCA9685's steps "
                                      "allow)")
                                  .arg(report.level->iterations)
                                  .arg(report.level->pwmStepTiltDeg, 0, 'f', 2)),
                 qPrintable(log));
        QVERIFY(child<QPushButton>(dialog, "commissionWrite")->isEnabled());

        const QString rigPath = dir_.filePath("rig.json"), twinPath = dir_.filePath("twin.json");
        // Written where there was none, the message says so and claims no backup.
        const QString fresh = dir_.filePath("fresh_rig.json");
        const QString wroteFresh = dialog->writeFiles(fresh, QString());
        QVERIFY2(wroteFresh.contains("(a new file)") && !wroteFresh.contains(".bak"),
                 qPrintable(wroteFresh));
        QVERIFY(!QFileInfo::exists(fresh + ".bak"));
        std::filesystem::copy_file(config::findDataFile("calib/rig.json"), rigPath.toStdString());
        const QString wrote = dialog->writeFiles(rigPath, twinPath);
        QVERIFY2(
            wrote.startsWith("Wrote") && wrote.contains("the old one kept as " + rigPath + ".bak"),
            qPrintable(wrote));
        const auto written = config::loadRigConfig(rigPath.toStdString());
        QCOMPARE(written.servos[0].hornLevelDeg, report.after.servos[0].hornLevelDeg);
        QVERIFY(QFileInfo::exists(rigPath + ".bak"));
        QVERIFY(std::abs(twin::loadTwinParamsFile(twinPath.toStdString()).cameraLatencyS - 0.08) <
                0.01);

        // A servo on a channel nothing drives: the run stops, says why, and writes nothing.
        const QString unplugged = dir_.filePath("unplugged.json");
        std::ofstream(unplugged.toStdString())
            << R"({"schema_version": 1, "twin": {"servo_channels": [0, 1, 9]}})";
        child<QLineEdit>(dialog, "commissionTwinFile")->setText(unplugged);
        child<QCheckBox>(dialog, "commissionStep_servos")->setChecked(true);
        QCOMPARE(dialog->start(), QString());
        QVERIFY(ended.wait(600000));
        QVERIFY(!ended.at(1).at(0).toBool());
        QVERIFY2(dialog->status().contains("channel 2 moves no servo"),
                 qPrintable(dialog->status()));
        QVERIFY(!child<QPushButton>(dialog, "commissionWrite")->isEnabled());
        const QString refusedRig = dir_.filePath("refused.json");
        QVERIFY(!dialog->writeFiles(refusedRig, {}).startsWith("Wrote"));
        QVERIFY(!QFileInfo::exists(refusedRig));
        QVERIFY(window->lastMessage().contains("No file written"));

        // Swapped servos, the fix not agreed beforehand: the run stops at the findings, and the
        // corrected rig file (alone) can be written.
        const QString swapped = dir_.filePath("swapped.json");
        std::ofstream(swapped.toStdString())
            << R"({"schema_version": 1, "twin": {"servo_channels": [1, 0, 2]}})";
        child<QLineEdit>(dialog, "commissionTwinFile")->setText(swapped);
        QCOMPARE(dialog->start(), QString());
        QVERIFY(ended.wait(600000));
        QVERIFY(!ended.at(2).at(0).toBool());
        QVERIFY2(dialog->status().contains("servo 2 is on channel 0"),
                 qPrintable(dialog->status()));
        QVERIFY(child<QPushButton>(dialog, "commissionWrite")->isEnabled());
        const QString corrected = dir_.filePath("corrected.json");
        QVERIFY(dialog->writeFiles(corrected, {}).contains("corrected channels"));
        const auto fixedRig = config::loadRigConfig(corrected.toStdString());
        QCOMPARE(fixedRig.servos[0].channel, 1);
        QCOMPARE(fixedRig.servos[1].channel, 0);

        // Closing the dialog mid-run stops the run where it is, with the plate levelled.
        child<QLineEdit>(dialog, "commissionTwinFile")->clear();
        QCOMPARE(dialog->start(), QString());
        static_cast<QDialog*>(dialog)->reject();  // the Close button, the Esc key
        QVERIFY(dialog->isVisible());             // not closed under a running step
        QVERIFY(ended.wait(600000));
        QVERIFY(!ended.at(2).at(0).toBool());
        QVERIFY2(dialog->status().contains("stopped by the operator"),
                 qPrintable(dialog->status()));
    }
};

QTEST_MAIN(GuiFilesTest)
#include "gui_files_test.moc"
