#include "main_window.hpp"

#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDesktopServices>
#include <QDir>
#include <QDockWidget>
#include <QKeyEvent>
#include <QLayout>
#include <QLineEdit>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QScrollArea>
#include <QSettings>
#include <QStatusBar>
#include <QTabBar>
#include <QTextEdit>
#include <QTimer>
#include <QToolBar>
#include <QToolButton>
#include <QUrl>
#include <opencv2/core/version.hpp>

#include "ballplate/common/version.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/link/firmware_flasher.hpp"
#include "ballplate/rig/alarm.hpp"
#include "ballplate/safety/supervisor.hpp"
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
#include "mode_selector.hpp"
#include "plots_panel.hpp"
#include "profile_actions.hpp"
#include "recording_control.hpp"
#include "source_panel.hpp"
#include "top_view_panel.hpp"
#include "tuner_offer.hpp"
#include "tuning_panel.hpp"
#include "user_files.hpp"

namespace ballplate::gui {
namespace {

// Below this width the window has one side column of panels, not two.
constexpr int kTwoColumnsFromPx = 1200;

// A recording's proposed name: the time it starts, so recordings do not overwrite each other.
QString recordingName() {
    return "telemetry_" + QDateTime::currentDateTime().toString("yyyyMMdd_HHmmss") + ".csv";
}

QDockWidget* dock(QMainWindow* window, QWidget* panel, const QString& title, const QString& name,
                  Qt::DockWidgetArea area) {
    auto* d = new QDockWidget(title, window);
    d->setObjectName(name);  // QSettings keys the layout by object name
    // Tighter than the style's spacing, so each panel shows whole in a 1280 × 800 window.
    for (QLayout* layout : panel->findChildren<QLayout*>()) {
        layout->setSpacing(4);
        layout->setContentsMargins(4, 4, 4, 4);
    }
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
    tuning_ = new TuningPanel(*host_);
    plots_ = new PlotsPanel(*host_);
    log_ = new LogPanel;
    dock(this, source_, tr("Source"), "source", Qt::LeftDockWidgetArea);
    dock(this, control_, tr("Control"), "control", Qt::LeftDockWidgetArea);
    dock(this, manual_, tr("Manual tilt"), "manual", Qt::LeftDockWidgetArea);
    dock(this, tuning_, tr("Tuning"), "tuning", Qt::LeftDockWidgetArea);
    QDockWidget* detectionDock =
        dock(this, detection_, tr("Ball detection"), "detection", Qt::RightDockWidgetArea);
    dock(this, topView_, tr("Top view"), "topview", Qt::RightDockWidgetArea);
    dock(this, topView_->takeSequenceControls(), tr("Sequence"), "sequence",
         Qt::LeftDockWidgetArea);
    connect(detectionDock, &QDockWidget::visibilityChanged, detection_,
            &DetectionPanel::setMaskWanted);
    dock(this, plots_, tr("Plots"), "plots", Qt::BottomDockWidgetArea);
    dock(this, log_, tr("Log"), "log", Qt::BottomDockWidgetArea);
    arrangeDocks();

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

void MainWindow::resetLayout() {
    arrangeDocks();
    sizeDocksForTheWindow();
}

void MainWindow::arrangeDocks() {
    const auto find = [this](const char* name) { return findChild<QDockWidget*>(name); };
    QDockWidget* source = find("source");
    QDockWidget* control = find("control");
    QDockWidget* sequence = find("sequence");
    QDockWidget* manual = find("manual");
    QDockWidget* tuning = find("tuning");
    QDockWidget* topView = find("topview");
    QDockWidget* detection = find("detection");
    QDockWidget* plots = find("plots");
    QDockWidget* log = find("log");
    const std::pair<QDockWidget*, Qt::DockWidgetArea> areas[] = {
        {control, Qt::LeftDockWidgetArea},    {sequence, Qt::LeftDockWidgetArea},
        {source, Qt::LeftDockWidgetArea},     {manual, Qt::LeftDockWidgetArea},
        {tuning, Qt::LeftDockWidgetArea},     {topView, Qt::RightDockWidgetArea},
        {detection, Qt::RightDockWidgetArea}, {plots, Qt::BottomDockWidgetArea},
        {log, Qt::BottomDockWidgetArea}};
    // Re-docking a shown window's panels grows it to their natural sizes: it keeps its own.
    const QSize keep = size();
    for (const auto& [d, area] : areas) {
        d->setFloating(false);
        removeDockWidget(d);
        addDockWidget(area, d);
        d->show();
    }
    // Each column is one group of tabs, so every panel has the column's whole height: on the
    // left Control (in front), Sequence (beside the top view it is clicked on), Manual tilt,
    // Tuning and Source; on the right the top view and the detection; plots and the log along
    // the bottom.
    tabifyDockWidget(control, sequence);
    tabifyDockWidget(sequence, manual);
    tabifyDockWidget(manual, tuning);
    tabifyDockWidget(tuning, source);
    control->raise();
    // A narrow window has one side column: the top view and the detection join its tabs.
    if (width() < kTwoColumnsFromPx) {
        tabifyDockWidget(tuning, topView);
        tabifyDockWidget(topView, detection);
        control->raise();
    } else {
        tabifyDockWidget(topView, detection);
        topView->raise();
    }
    tabifyDockWidget(plots, log);
    plots->raise();
    if (isVisible() && !isMaximized() && !isFullScreen())
        resize(keep);
    keepDockTabsWhole();
}

void MainWindow::sizeDocksForTheWindow() {
    // Side columns as wide as the panels' forms ask, the camera taking what is left, plots a
    // fifth of the height.
    const int width = std::max(1024, this->width());
    const int height = std::max(700, this->height());
    const int left = std::clamp(width * 34 / 100, 430, 520);
    const int right = std::clamp(width * 30 / 100, 330, 480);
    if (width < kTwoColumnsFromPx)
        resizeDocks({findChild<QDockWidget*>("control")}, {left}, Qt::Horizontal);
    else
        resizeDocks({findChild<QDockWidget*>("control"), findChild<QDockWidget*>("topview")},
                    {left, right}, Qt::Horizontal);
    resizeDocks({findChild<QDockWidget*>("plots")}, {std::clamp(height * 24 / 100, 185, 250)},
                Qt::Vertical);
}

void MainWindow::showEvent(QShowEvent* event) {
    QMainWindow::showEvent(event);
    // The first layout is made for the window as it first shows (one side column or two, and
    // their widths); a saved one is the operator's and stays as it was. Sizes are set once the
    // layout has taken the window's size.
    if (!layoutSized_ && !restoredLayout_) {
        arrangeDocks();
        QTimer::singleShot(0, this, &MainWindow::sizeDocksForTheWindow);
    }
    layoutSized_ = true;
}

void MainWindow::keepDockTabsWhole() {
    // Dock tabs scroll rather than cut their names to "So…/Man…".
    for (QTabBar* bar : findChildren<QTabBar*>()) {
        bar->setElideMode(Qt::ElideNone);
        bar->setUsesScrollButtons(true);
    }
}

void MainWindow::buildSafetyBar() {
    auto* bar = new QToolBar(tr("Safety"), this);
    bar->setObjectName("safety");
    bar->setMovable(false);
    bar->setFloatable(false);
    bar->toggleViewAction()->setVisible(false);  // it cannot be hidden
    addToolBar(Qt::TopToolBarArea, bar);
    stopAction_ = new QAction(tr("STOP"), this);
    stopAction_->setObjectName("stopAction");
    stopAction_->setToolTip(
        tr("Stop the plate now: level, controller off. Esc always; Space unless a text field "
           "has the focus or a dialog is in front"));
    stopAction_->setShortcuts({QKeySequence(Qt::Key_Escape), QKeySequence(Qt::Key_Space)});
    stopAction_->setShortcutContext(Qt::ApplicationShortcut);
    connect(stopAction_, &QAction::triggered, this, &MainWindow::emergencyStop);
    bar->addAction(stopAction_);
    if (auto* button = qobject_cast<QToolButton*>(bar->widgetForAction(stopAction_))) {
        button->setObjectName("stopButton");
        button->setFocusPolicy(Qt::NoFocus);
        exemptFromDialogs(button);  // a click on it stops the plate while any dialog is open
        button->setMinimumSize(110, 40);
        button->setStyleSheet(
            "QToolButton { background: #c62828; color: white; font-weight: bold; font-size: 16px;"
            " border-radius: 4px; padding: 4px 14px; }"
            "QToolButton:pressed { background: #8e0000; }");
    }
    bar->addSeparator();
    modes_ = new ModeSelector(*host_, *bar, this);
    bar->addSeparator();
    faultBanner_ = new QLabel;
    faultBanner_->setObjectName("faultBanner");
    faultBanner_->setStyleSheet(
        "QLabel { background: #b71c1c; color: white; font-weight: bold; padding: 6px 10px; }");
    faultBanner_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
    faultBanner_->setWordWrap(true);
    // A toolbar shows its widgets by their actions' visibility, not the widgets' own.
    faultAction_ = bar->addWidget(faultBanner_);
    clearAction_ = bar->addAction(tr("Clear"), this, [this] { host_->clearFault(); });
    clearAction_->setObjectName("clearFaultAction");
    clearAction_->setToolTip(
        tr("Acknowledge: clears the stop and the firmware's alarm; the plate stays level until "
           "you choose Balance or Manual again"));
    faultAction_->setVisible(false);
    clearAction_->setVisible(false);
}

void MainWindow::emergencyStop() {
    const std::string failures = safety::describeStopFailures(host_->stopEveryRig());
    if (!failures.empty()) {
        tell(tr("STOP did not reach every rig: %1").arg(QString::fromStdString(failures)), true);
        return;
    }
    tell(tr("STOP: the plate is levelled and the controller is off"), false);
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
    const bool key = event->type() == QEvent::KeyPress || event->type() == QEvent::ShortcutOverride;
    if (!key || closed_)
        return QMainWindow::eventFilter(watched, event);
    auto* keyEvent = static_cast<QKeyEvent*>(event);
    const bool plain = (keyEvent->modifiers() & ~Qt::KeypadModifier) == Qt::NoModifier;
    const bool escape = plain && keyEvent->key() == Qt::Key_Escape;
    const bool space = plain && keyEvent->key() == Qt::Key_Space;
    auto* widget = qobject_cast<QWidget*>(watched);
    if (!(escape || space) || !widget || !isOurs(widget))
        return QMainWindow::eventFilter(watched, event);
    // The rule (STOP's tooltip and Help → Keys say it): Esc always stops; Space stops unless
    // a text field has the focus (it types) or a dialog is in front (it presses the button).
    if (space && (isTextEntry(QApplication::focusWidget()) || widget->window() != this))
        return QMainWindow::eventFilter(watched, event);
    if (event->type() == QEvent::ShortcutOverride) {
        event->accept();  // deliver it as a key press, which the next branch takes
        return true;
    }
    if (!keyEvent->isAutoRepeat())
        stopAction_->trigger();
    // An open menu closes as well; a dialog stays open (its Cancel is a click away).
    return !qobject_cast<QMenu*>(widget->window());
}

bool MainWindow::isOurs(const QWidget* widget) const {
    // This window, its menus and its dialogs (the wizard, message boxes, file dialogs), not
    // another application's.
    for (const QWidget* w = widget; w; w = w->parentWidget()) {
        if (w == this)
            return true;
    }
    return false;
}

bool MainWindow::isTextEntry(const QWidget* widget) {
    if (qobject_cast<const QLineEdit*>(widget) || qobject_cast<const QTextEdit*>(widget) ||
        qobject_cast<const QPlainTextEdit*>(widget))
        return true;
    const auto* combo = qobject_cast<const QComboBox*>(widget);
    return combo && combo->isEditable();
}

QString MainWindow::sessionFile() const {
    if (!options_.sessionFile.isEmpty())
        return options_.sessionFile;
    return QString::fromStdString((config::userConfigDir() / "last_session.json").string());
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(
        tr("&Open profile…"), this,
        [this] {
            const QString path =
                chooseFileToOpen(this, tr("Open profile"), {}, tr("Profiles (*.json)"));
            if (!path.isEmpty())
                loadProfileFile(path);
        },
        QKeySequence::Open);
    file->addAction(
        tr("&Save profile as…"), this,
        [this] {
            const QString path = chooseFileToSave(this, tr("Save profile"),
                                                  proposedUserFile("profiles", "profile.json"),
                                                  tr("Profiles (*.json)"));
            if (!path.isEmpty())
                saveProfileFile(path);
        },
        QKeySequence::SaveAs);
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close, QKeySequence::Quit);

    QMenu* record = menuBar()->addMenu(tr("&Record"));
    record->addAction(tr("Record &telemetry…"), this, [this] {
        const QString path =
            chooseFileToSave(this, tr("Telemetry CSV"),
                             proposedUserFile("recordings", recordingName()), tr("CSV (*.csv)"));
        if (!path.isEmpty())
            startRecording(path, {});
    });
    record->addAction(tr("Record telemetry and &video…"), this, [this] {
        const QString path =
            chooseFileToSave(this, tr("Telemetry CSV"),
                             proposedUserFile("recordings", recordingName()), tr("CSV (*.csv)"));
        if (!path.isEmpty())
            startRecording(
                path, QFileInfo(path).path() + "/" + QFileInfo(path).completeBaseName() + ".avi");
    });
    record->addAction(tr("&Stop recording"), this, &MainWindow::stopRecording);
    record->addSeparator();
    record->addAction(tr("Stream telemetry over &UDP…"), this, [this] {
        bool ok = false;
        const QString target = askForText(
            this, tr("Stream telemetry"),
            tr("Every tick as JSON over UDP to (PlotJuggler: UDP server, JSON, port 9870):"),
            streamTarget_, &ok);
        if (ok)
            startStreaming(target);
    });
    record->addAction(tr("Stop &streaming"), this, &MainWindow::stopStreaming);
    record->addSeparator();
    record->addAction(tr("Take setpoints from UDP…"), this, [this] {
        bool ok = false;
        const QString address =
            askForText(this, tr("Setpoints from UDP"),
                       tr("Listen for {\"x_m\": …, \"y_m\": …} datagrams on [host:]port (127.0.0.1 "
                          "unless a host is given):"),
                       listenAddress_, &ok);
        if (ok)
            startListening(address);
    });
    record->addAction(tr("Stop taking setpoints"), this, &MainWindow::stopListening);

    QMenu* tools = menuBar()->addMenu(tr("&Tools"));
    tools->addAction(stopAction_);
    tools->addSeparator();
    tools->addAction(tr("&Calibrate the camera…"), this, [this] { openCalibrationWizard(); });
    tools->addAction(tr("&Level the plate"), this, [this] { manual_->level(); });
    tools->addSeparator();
    tools->addAction(tr("C&ommission the rig…"), this, [this] { openCommissionDialog(); });
    tools->addAction(tr("&Flash firmware…"), this, [this] { openFlashDialog(); });

    QMenu* view = menuBar()->addMenu(tr("&View"));
    for (QDockWidget* d : findChildren<QDockWidget*>())
        view->addAction(d->toggleViewAction());
    view->addSeparator();
    QAction* reset = view->addAction(tr("&Reset layout"), this, &MainWindow::resetLayout);
    reset->setObjectName("resetLayoutAction");

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    // A Help entry that shows `text` in a box nothing waits on.
    const auto addInformation = [this, help](const QString& entry, const QString& title,
                                             const QString& text, const char* actionName,
                                             const char* boxName) {
        QAction* action = help->addAction(entry, this, [this, title, text, boxName] {
            auto* box =
                new QMessageBox(QMessageBox::Information, title, text, QMessageBox::Ok, this);
            box->setObjectName(boxName);
            box->setAttribute(Qt::WA_DeleteOnClose);
            showDialog(box);
        });
        action->setObjectName(actionName);
    };
    addInformation(tr("&Stopping keys…"), tr("Stopping the plate"), stopKeysText(),
                   "stopKeysAction", "stopKeysHelp");
    addInformation(tr("&Keyboard shortcuts…"), tr("Keyboard shortcuts"), shortcutsText(),
                   "shortcutsAction", "shortcutsHelp");
    QAction* manual = help->addAction(tr("Operator's &manual (README)"), this, [this] {
        const std::string path = config::findManual();
        if (path.empty() ||
            !QDesktopServices::openUrl(QUrl::fromLocalFile(QString::fromStdString(path))))
            tell(path.empty() ? tr("The manual (README.md) is not installed here")
                              : tr("No program to open %1").arg(QString::fromStdString(path)),
                 true);
    });
    manual->setObjectName("manualAction");
    help->addSeparator();
    addInformation(tr("&About ballplate"), tr("About ballplate"), aboutText(), "aboutAction",
                   "aboutBox");
}

QString MainWindow::shortcutsText() {
    return stopKeysText() +
           tr("\n\nManual tilt panel (with the focus in it): the arrow keys tilt the plate by the "
              "jog step (Up/Down about x, Right/Left about y), Home levels it.\n"
              "Ctrl+O opens a profile, Ctrl+Shift+S saves one, Ctrl+Q quits (the plate is "
              "levelled first).\n"
              "Numbers apply on Enter or when the field loses the focus; the mouse wheel changes "
              "a field only once it has the focus.");
}

QString MainWindow::aboutText() {
    return tr("ballplate %1\nFirmware %2, serial protocol %3\nBuilt with GCC %4, Qt %5, "
              "OpenCV %6\nA ball balanced on a camera-watched, servo-tilted plate.")
        .arg(QString::fromStdString(common::appVersion()),
             QString::fromStdString(link::shippedFirmwareVersion()))
        .arg(link::shippedProtocolVersion())
        .arg(QStringLiteral(__VERSION__), QStringLiteral(QT_VERSION_STR),
             QStringLiteral(CV_VERSION));
}

QString MainWindow::stopKeysText() {
    return tr(
        "STOP levels the plate and turns the controller off, on every connected rig and "
        "any commissioning run.\n\n"
        "Esc: always, wherever the focus is, with a menu open or in a dialog.\n"
        "Space: unless a text field has the focus (Space types there) or a dialog is in "
        "front (Space presses its button).\n"
        "The red STOP button: always, also while a dialog is open.\n\n"
        "Clear ends the stop; the plate stays level until you choose Level, then Manual or "
        "Balance.");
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
