#include "main_window.hpp"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFile>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/rig/alarm.hpp"
#include "operator_habits.hpp"

#include "calibration_wizard.hpp"
#include "camera_panel.hpp"
#include "commission_dialog.hpp"
#include "control_panel.hpp"
#include "detection_panel.hpp"
#include "flash_dialog.hpp"
#include "live_stop_dialogs.hpp"
#include "log_panel.hpp"
#include "manual_panel.hpp"
#include "plots_panel.hpp"
#include "profile_actions.hpp"
#include "recording_control.hpp"
#include "source_panel.hpp"
#include "top_view_panel.hpp"
#include "tuner_offer.hpp"
#include "tuning_panel.hpp"

namespace ballplate::gui {

MainWindow::MainWindow(const config::RigConfig& rig, const pipeline::TwinAssets& assets,
                       const GuiOptions& options, QWidget* parent)
    : QMainWindow(parent),
      options_(options),
      host_(std::make_unique<LoopHost>(rig, assets, options.twinSpeed)) {
    setWindowTitle(tr("ballplate"));
    camera_ = new CameraPanel(*host_);
    setCentralWidget(camera_);
    source_ = new SourcePanel(*host_);
    topView_ = new TopViewPanel(*host_);
    detection_ = new DetectionPanel(*host_);
    manual_ = new ManualPanel(*host_);
    control_ = new ControlPanel(*host_);
    tuning_ = new TuningPanel(*host_);
    plots_ = new PlotsPanel(*host_);
    log_ = new LogPanel;
    buildDocks();

    profiles_ = std::make_unique<ProfileActions>(*host_, *source_, *topView_);
    recording_ = std::make_unique<RecordingControl>(*host_, options.rigFile);
    auto* tunerOffer = new TunerOffer(*host_, this);
    connect(tunerOffer, &TunerOffer::tuneAsked, this, [this] {
        if (QDockWidget* tuning = findChild<QDockWidget*>("tuning")) {
            tuning->show();
            tuning->raise();
        }
    });
    connect(camera_, &CameraPanel::pixelClicked, detection_, &DetectionPanel::pickColour);
    connect(control_, &ControlPanel::disturbed, plots_, &PlotsPanel::restartSettling);
    connect(source_, &SourcePanel::problem, this, [this](QString m) { tell(m, true); });
    connect(host_.get(), &LoopHost::loopError, this, [this](QString m) { tell(m, true); });
    connect(host_.get(), &LoopHost::modeNote, this, [this](QString m) { tell(m, false); });
    connect(&OperatorNotices::instance(), &OperatorNotices::notice, this, [this](QString m) {
        lastMessage_ = m;
        statusBar()->showMessage(m, 5000);
    });
    connect(host_.get(), &LoopHost::snapshotReady, this, &MainWindow::showStatus);

    fpsLabel_ = new QLabel;
    latencyLabel_ = new QLabel;
    ballLabel_ = new QLabel;
    ballLabel_->setObjectName("ballState");
    plateLabel_ = new QLabel;
    plateLabel_->setObjectName("plateState");
    linkLabel_ = new QLabel;
    recordLabel_ = new QLabel;
    modeLabel_ = new QLabel;
    modeLabel_->setObjectName("modeLabel");
    streamLabel_ = new QLabel;
    setpointsLabel_ = new QLabel;
    setpointsLabel_->setObjectName("setpointsSource");
    for (QLabel* label : {modeLabel_, fpsLabel_, latencyLabel_, ballLabel_, plateLabel_, linkLabel_,
                          recordLabel_, streamLabel_, setpointsLabel_})
        statusBar()->addPermanentWidget(label);
    buildSafetyBar();
    buildMenus();
    guardOperatorInputs(this);
    qApp->installEventFilter(this);
    // Qt's own file dialogs: they pass keys through the filter above, so Esc stops in them too
    // (live_stop_dialogs.hpp keeps the STOP button clickable beside them).
    QCoreApplication::setAttribute(Qt::AA_DontUseNativeDialogs);

    QSettings layout;
    restoreGeometry(layout.value("window/geometry").toByteArray());
    restoredLayout_ = restoreState(layout.value("window/state").toByteArray());
    keepDockTabsWhole();
    for (QDockWidget* d : findChildren<QDockWidget*>())  // the operator re-docks: new tab bars
        connect(d, &QDockWidget::dockLocationChanged, this, &MainWindow::keepDockTabsWhole,
                Qt::QueuedConnection);
    if (options_.restoreSession && QFile::exists(sessionFile()))
        loadProfileFile(sessionFile());
    host_->start();
}

MainWindow::~MainWindow() {
    qApp->removeEventFilter(this);
    if (!closed_)
        close();
    // The panels hold the loop host by reference, and QWidget deletes them only after the host
    // (a member) is gone: deleting one dock shows the next in its tab group, whose panel then
    // reaches for the host. So they go first, while it is still there.
    qDeleteAll(findChildren<QDockWidget*>(QString(), Qt::FindDirectChildrenOnly));
    delete takeCentralWidget();
}

QString MainWindow::sessionFile() const {
    if (!options_.sessionFile.isEmpty())
        return options_.sessionFile;
    return QString::fromStdString((config::userConfigDir() / "last_session.json").string());
}

pipeline::Profile MainWindow::currentProfile() const {
    return profiles_->current();
}

bool MainWindow::loadProfileFile(const QString& path) {
    if (const QString problem = profiles_->load(path); !problem.isEmpty()) {
        tell(tr("Profile refused, settings unchanged: %1").arg(problem), true);
        return false;
    }
    tell(tr("Profile %1 loaded").arg(path), false);
    return true;
}

bool MainWindow::saveProfileFile(const QString& path) {
    if (const QString problem = profiles_->save(path); !problem.isEmpty()) {
        tell(tr("Profile not saved: %1").arg(problem), true);
        return false;
    }
    return true;
}

bool MainWindow::startRecording(const QString& csvPath, const QString& videoPath) {
    if (const QString problem = recording_->start(csvPath, videoPath); !problem.isEmpty()) {
        tell(tr("Not recording: %1").arg(problem), true);
        return false;
    }
    recordLabel_->setText(tr("● recording"));
    tell(tr("Recording to %1").arg(csvPath), false);
    return true;
}

void MainWindow::stopRecording() {
    if (!recording_->active())
        return;
    const auto dropped = recording_->stop();
    recordLabel_->clear();
    tell(dropped ? tr("Recording stopped (%1 ticks dropped: the disk was too slow)").arg(dropped)
                 : tr("Recording stopped"),
         dropped > 0);
}

bool MainWindow::startStreaming(const QString& target) {
    try {
        auto stream = std::make_shared<pipeline::TelemetryStream>(
            pipeline::StreamTarget::parse(target.trimmed().toStdString()));
        host_->service().setStream(stream);
    } catch (const std::exception& e) {
        tell(tr("Not streaming: %1").arg(QString::fromUtf8(e.what())), true);
        return false;
    }
    streamTarget_ = target.trimmed();
    streamLabel_->setText(tr("⇢ UDP %1").arg(streamTarget_));
    tell(tr("Streaming telemetry to %1").arg(streamTarget_), false);
    return true;
}

bool MainWindow::startListening(const QString& address) {
    std::shared_ptr<pipeline::SetpointListener> listener;
    try {
        listener = std::make_shared<pipeline::SetpointListener>(
            pipeline::ListenAddress::parse(address.trimmed().toStdString()),
            host_->rig().geometry.plateRadiusM);
    } catch (const std::exception& e) {
        tell(tr("Not taking setpoints: %1").arg(QString::fromUtf8(e.what())), true);
        return false;
    }
    listenAddress_ = QString::fromStdString(listener->address().text());
    // The loop's thread owns it from here; the status bar shows what it hears.
    host_->service().post(
        [listener](pipeline::ControlLoop& loop) { loop.listenForSetpoints(listener); });
    tell(tr("Taking setpoints from UDP %1").arg(listenAddress_), false);
    return true;
}

void MainWindow::stopListening() {
    host_->service().post([](pipeline::ControlLoop& loop) { loop.listenForSetpoints(nullptr); });
    setpointsLabel_->clear();
}

void MainWindow::stopStreaming() {
    host_->service().setStream(nullptr);
    streamLabel_->clear();
}

CalibrationWizard* MainWindow::openCalibrationWizard() {
    auto* wizard = new CalibrationWizard(*host_, this);
    wizard->setAttribute(Qt::WA_DeleteOnClose);
    connect(wizard, &CalibrationWizard::calibrationInUse, source_,
            &SourcePanel::setCalibrationFile);
    guardOperatorInputs(wizard);
    tell(tr("Calibrating: the controller is off and the plate level until the wizard closes"),
         false);
    wizard->show();
    return wizard;
}

CommissionDialog* MainWindow::openCommissionDialog() {
    auto* dialog = new CommissionDialog(
        host_->rig(), host_->assets(),
        [this] {
            RealRigChoice choice;
            choice.port = source_->chosenPort();
            choice.camera = source_->cameraChoice();
            choice.calibrationFile = source_->calibrationFile();
            choice.level = currentProfile().levelReference;
            if (const SnapshotPtr s = host_->latest()) {
                choice.loopHoldsTheCamera = s->feedKind == pipeline::FeedKind::Camera;
                if (s->rigKind == rig::RigKind::Serial)  // the rig it would commission
                    choice.port = QString::fromStdString(s->rigName);
            }
            return choice;
        },
        this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    guardOperatorInputs(dialog);
    connect(dialog, &CommissionDialog::finished, this,
            [this](bool ok, const QString& message) { tell(message, !ok); });
    dialog->show();
    return dialog;
}

FlashDialog* MainWindow::openFlashDialog() {
    auto* dialog = new FlashDialog(this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    guardOperatorInputs(dialog);
    connect(dialog, &FlashDialog::flashed, this,
            [this](bool ok, const QString& message) { tell(message, !ok); });
    dialog->show();
    return dialog;
}

void MainWindow::tell(const QString& message, bool warn) {
    lastMessage_ = message;
    if (warn)
        qCWarning(lcWindow).noquote() << message;
    else
        qCInfo(lcWindow).noquote() << message;
    statusBar()->showMessage(message, warn ? 15000 : 5000);
    if (warn) {
        auto* box =
            new QMessageBox(QMessageBox::Warning, tr("ballplate"), message, QMessageBox::Ok, this);
        box->setAttribute(Qt::WA_DeleteOnClose);
        showDialog(box);  // nothing waits for the operator to read it
    }
}

QString MainWindow::modeText() const {
    return modeLabel_->text();
}

QString MainWindow::faultText() const {
    return faultAction_->isVisible() ? faultBanner_->text() : QString();
}

void MainWindow::showFault(const SnapshotPtr& s) {
    QString banner;
    if (s->link.alarm != 0) {
        banner = tr("ALARM %1: %2")
                     .arg(s->link.alarm)
                     .arg(QString::fromStdString(rig::alarmMeaning(s->link.alarm)));
    } else if (!s->fault.empty()) {
        banner = tr("STOPPED: %1").arg(QString::fromStdString(s->fault));
    }
    if (!s->fault.empty() && s->fault != shownFault_) {
        // A new fault: the settings go to Level, so the operator chooses to restart.
        host_->changeSettings([](pipeline::LoopSettings& settings) {
            settings.mode = pipeline::LoopMode::Level;
            settings.manualTilt = {};
        });
        tell(tr("Stopped: %1").arg(QString::fromStdString(s->fault)), false);
    }
    shownFault_ = s->fault;
    if (banner.isEmpty() && s->stopped)
        banner = tr("Held level%1: choose Manual or Balance to move the plate again")
                     .arg(s->armingReason.empty()
                              ? QString()
                              : tr(" (%1)").arg(QString::fromStdString(s->armingReason)));
    const bool show = !banner.isEmpty();
    faultBanner_->setText(banner);
    faultAction_->setVisible(show);
    clearAction_->setVisible(show && (s->link.alarm != 0 || !s->fault.empty()));
    QString mode = s->link.alarm != 0                       ? tr("Alarm")
                   : s->stopped                             ? tr("Stopped")
                   : s->mode == pipeline::LoopMode::Balance ? tr("Balance")
                   : s->mode == pipeline::LoopMode::Manual  ? tr("Manual")
                                                            : tr("Level");
    modeLabel_->setText(tr("mode: %1").arg(mode));
    modeLabel_->setStyleSheet(s->link.alarm != 0 || s->stopped
                                  ? "QLabel { color: white; background: #b71c1c; padding: 0 4px; }"
                                  : QString());
}

void MainWindow::announceBall(const SnapshotPtr& s) {
    if (ballWasOnPlate_ && !s->twinBallOnPlate)
        tell(tr("The ball fell off the plate"), false);
    else if (ballWasFound_ && !s->ballFound && s->twinBallOnPlate)
        tell(tr("Ball lost: %1").arg(QString::fromStdString(s->ballProblem)), false);
    ballWasFound_ = s->ballFound;
    ballWasOnPlate_ = s->twinBallOnPlate;
    // The camera may still show a ball the twin knows has gone over the edge (latency).
    ballLabel_->setText(!s->twinBallOnPlate                     ? tr("ball fell off")
                        : DetectionPanel::onlyPartOfTheBall(*s) ? tr("ball ⚠ only part in the mask")
                        : s->ballFound                          ? tr("ball ✔")
                                                                : tr("ball lost"));
}

void MainWindow::showStatus(const SnapshotPtr& s) {
    showFault(s);
    announceBall(s);
    fpsLabel_->setText(tr("%1 fps").arg(s->fps, 0, 'f', 1));
    latencyLabel_->setText(tr("latency %1 ms").arg(s->timings.endToEndS * 1000.0, 0, 'f', 0));
    setpointsLabel_->setText(
        s->setpointSource.empty()
            ? QString()
            : tr("setpoints ⇠ %1").arg(QString::fromStdString(s->setpointSource)));
    // A lost plate says why (the board hidden, too few corners, a jump no plate makes): the last
    // reason stays beside it until the plate is back.
    if (s->plateFound)
        plateLabel_->setText(tr("plate ✔"));
    else
        plateLabel_->setText(s->plateProblem.empty()
                                 ? tr("plate ✘")
                                 : tr("plate ✘ %1").arg(QString::fromStdString(s->plateProblem)));
    if (!s->rigKind) {
        linkLabel_->setText(tr("no rig"));  // a real camera and no serial link
    } else if (s->rigKind == rig::RigKind::Twin) {
        linkLabel_->setText(tr("twin"));
    } else {
        linkLabel_->setText(s->link.alarm       ? tr("link: ALARM %1").arg(s->link.alarm)
                            : s->link.connected ? tr("link ok")
                                                : tr("link down"));
    }
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (!closed_) {
        closed_ = true;
        stopRecording();
        saveProfileFile(sessionFile());
        QSettings layout;
        layout.setValue("window/geometry", saveGeometry());
        layout.setValue("window/state", saveState());
        host_->shutdown();  // levels the plate, stops the link and the camera
    }
    event->accept();
}

}  // namespace ballplate::gui
