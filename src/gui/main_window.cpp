#include "main_window.hpp"

#include <QCloseEvent>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QMenuBar>
#include <QMessageBox>
#include <QScrollArea>
#include <QSettings>
#include <QStandardPaths>
#include <QStatusBar>

#include "calibration_wizard.hpp"
#include "camera_panel.hpp"
#include "control_panel.hpp"
#include "detection_panel.hpp"
#include "manual_panel.hpp"
#include "plots_panel.hpp"
#include "profile_actions.hpp"
#include "recording_control.hpp"
#include "source_panel.hpp"
#include "top_view_panel.hpp"

namespace ballplate::gui {
namespace {

QDockWidget* dock(QMainWindow* window, QWidget* panel, const QString& title, const QString& name,
                  Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, window);
    d->setObjectName(name);  // QSettings keys the layout by object name
    // A panel may be squeezed below its natural size (a laptop screen) and scrolls instead.
    auto* scroll = new QScrollArea;
    scroll->setWidget(panel);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    d->setWidget(scroll);
    window->addDockWidget(area, d);
    return d;
}

}  // namespace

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
    plots_ = new PlotsPanel(*host_);
    QDockWidget* sourceDock = dock(this, source_, tr("Source"), "source", Qt::LeftDockWidgetArea);
    QDockWidget* controlDock =
        dock(this, control_, tr("Control"), "control", Qt::LeftDockWidgetArea);
    QDockWidget* manualDock =
        dock(this, manual_, tr("Manual tilt"), "manual", Qt::LeftDockWidgetArea);
    tabifyDockWidget(sourceDock, manualDock);
    controlDock->raise();
    QDockWidget* topDock = dock(this, topView_, tr("Top view"), "topview", Qt::RightDockWidgetArea);
    QDockWidget* detectionDock =
        dock(this, detection_, tr("Ball detection"), "detection", Qt::RightDockWidgetArea);
    tabifyDockWidget(topDock, detectionDock);
    topDock->raise();
    connect(detectionDock, &QDockWidget::visibilityChanged, detection_,
            &DetectionPanel::setMaskWanted);
    QDockWidget* plotsDock = dock(this, plots_, tr("Plots"), "plots", Qt::BottomDockWidgetArea);
    // A first layout that shows the panels whole on a 1600 × 1000 window; the operator's own
    // layout, once saved, replaces it.
    resizeDocks({controlDock, topDock}, {470, 470}, Qt::Horizontal);
    resizeDocks({plotsDock}, {250}, Qt::Vertical);

    profiles_ = std::make_unique<ProfileActions>(*host_, *source_);
    recording_ = std::make_unique<RecordingControl>(*host_);
    connect(camera_, &CameraPanel::pixelClicked, detection_, &DetectionPanel::pickColour);
    connect(source_, &SourcePanel::problem, this, [this](QString m) { tell(m, true); });
    connect(host_.get(), &LoopHost::loopError, this, [this](QString m) { tell(m, true); });
    connect(host_.get(), &LoopHost::snapshotReady, this, &MainWindow::showStatus);

    fpsLabel_ = new QLabel;
    latencyLabel_ = new QLabel;
    ballLabel_ = new QLabel;
    plateLabel_ = new QLabel;
    linkLabel_ = new QLabel;
    recordLabel_ = new QLabel;
    for (QLabel* label :
         {fpsLabel_, latencyLabel_, ballLabel_, plateLabel_, linkLabel_, recordLabel_})
        statusBar()->addPermanentWidget(label);
    buildMenus();

    QSettings layout;
    restoreGeometry(layout.value("window/geometry").toByteArray());
    restoreState(layout.value("window/state").toByteArray());
    if (options_.restoreSession && QFile::exists(sessionFile()))
        loadProfileFile(sessionFile());
    host_->start();
}

MainWindow::~MainWindow() {
    if (!closed_)
        close();
}

QString MainWindow::sessionFile() const {
    if (!options_.sessionFile.isEmpty())
        return options_.sessionFile;
    return QStandardPaths::writableLocation(QStandardPaths::AppConfigLocation) +
           "/last_session.json";
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(
        tr("&Open profile…"), this,
        [this] {
            const QString path =
                QFileDialog::getOpenFileName(this, tr("Open profile"), {}, tr("Profiles (*.json)"));
            if (!path.isEmpty())
                loadProfileFile(path);
        },
        QKeySequence::Open);
    file->addAction(
        tr("&Save profile as…"), this,
        [this] {
            const QString path = QFileDialog::getSaveFileName(
                this, tr("Save profile"), "profile.json", tr("Profiles (*.json)"));
            if (!path.isEmpty())
                saveProfileFile(path);
        },
        QKeySequence::SaveAs);
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close, QKeySequence::Quit);

    QMenu* record = menuBar()->addMenu(tr("&Record"));
    record->addAction(tr("Record &telemetry…"), this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Telemetry CSV"),
                                                          "telemetry.csv", tr("CSV (*.csv)"));
        if (!path.isEmpty())
            startRecording(path, {});
    });
    record->addAction(tr("Record telemetry and &video…"), this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Telemetry CSV"),
                                                          "telemetry.csv", tr("CSV (*.csv)"));
        if (!path.isEmpty())
            startRecording(
                path, QFileInfo(path).path() + "/" + QFileInfo(path).completeBaseName() + ".avi");
    });
    record->addAction(tr("&Stop recording"), this, &MainWindow::stopRecording);

    QMenu* tools = menuBar()->addMenu(tr("&Tools"));
    tools->addAction(tr("&Calibrate the camera…"), this, [this] { openCalibrationWizard(); });
    tools->addAction(tr("&Level the plate"), this, [this] { manual_->level(); });

    QMenu* view = menuBar()->addMenu(tr("&View"));
    for (QDockWidget* d : findChildren<QDockWidget*>())
        view->addAction(d->toggleViewAction());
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

CalibrationWizard* MainWindow::openCalibrationWizard() {
    auto* wizard = new CalibrationWizard(*host_, this);
    wizard->setAttribute(Qt::WA_DeleteOnClose);
    wizard->show();
    return wizard;
}

void MainWindow::tell(const QString& message, bool warn) {
    lastMessage_ = message;
    statusBar()->showMessage(message, warn ? 15000 : 5000);
    if (warn) {
        auto* box =
            new QMessageBox(QMessageBox::Warning, tr("ballplate"), message, QMessageBox::Ok, this);
        box->setAttribute(Qt::WA_DeleteOnClose);
        box->open();  // not exec(): nothing waits for the operator to read it
    }
}

void MainWindow::showStatus(const SnapshotPtr& s) {
    fpsLabel_->setText(tr("%1 fps").arg(s->fps, 0, 'f', 1));
    latencyLabel_->setText(tr("latency %1 ms").arg(s->timings.endToEndS * 1000.0, 0, 'f', 0));
    ballLabel_->setText(s->ballFound ? tr("ball ✔") : tr("ball ✘"));
    plateLabel_->setText(s->plateFound ? tr("plate ✔") : tr("plate ✘"));
    if (s->rigName.empty()) {
        linkLabel_->setText(tr("no rig"));  // a real camera and no serial link
    } else if (s->rigName == "digital twin") {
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
