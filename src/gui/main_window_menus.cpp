#include "main_window.hpp"

// MainWindow: the menus and the Help texts.

#include <QDateTime>
#include <QDesktopServices>
#include <QDockWidget>
#include <QFileInfo>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QUrl>
#include <opencv2/core/version.hpp>

#include "ballplate/common/version.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/link/firmware_flasher.hpp"

#include "live_stop_dialogs.hpp"
#include "manual_panel.hpp"
#include "user_files.hpp"

namespace ballplate::gui {
namespace {

// A recording's proposed name: the time it starts, so recordings do not overwrite each other.
QString recordingName() {
    return "telemetry_" + QDateTime::currentDateTime().toString("yyyyMMdd_HHmmss") + ".csv";
}

}  // namespace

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

}  // namespace ballplate::gui
