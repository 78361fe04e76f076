#include "source_panel.hpp"

#include <QFileInfo>
#include <QMessageBox>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/link/serial_port.hpp"
#include "ballplate/pipeline/capture_feed.hpp"
#include "ballplate/pipeline/recording_info.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "live_stop_dialogs.hpp"
#include "ui_source_panel.h"

namespace ballplate::gui {
namespace {

const QSize kResolutions[] = {{640, 480}, {1280, 720}, {1920, 1080}};

// A request that reports `message` as the loop's error (from a helper thread).
pipeline::LoopService::Request failure(const std::string& message) {
    return [message](pipeline::ControlLoop&) { throw std::runtime_error(message); };
}

}  // namespace

SourcePanel::SourcePanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), host_(host), ui_(std::make_unique<Ui::SourcePanel>()) {
    ui_->setupUi(this);
    connect(ui_->applySource, &QPushButton::clicked, this, [this] { applySource(); });
    connect(ui_->browseVideo, &QPushButton::clicked, this, [this] {
        const QString file =
            chooseFileToOpen(this, tr("Recorded video"), {}, tr("Video (*.avi *.mp4 *.mkv)"));
        if (!file.isEmpty()) {
            ui_->videoPath->setText(file);
            ui_->videoRadio->setChecked(true);
        }
    });
    connect(ui_->browseCalibration, &QPushButton::clicked, this, [this] {
        const QString file =
            chooseFileToOpen(this, tr("Camera calibration"), {}, tr("OpenCV YAML (*.yml *.yaml)"));
        if (!file.isEmpty())
            ui_->calibrationPath->setText(file);
    });
    connect(ui_->refreshPorts, &QPushButton::clicked, this, &SourcePanel::refreshPorts);
    connect(ui_->connectButton, &QPushButton::clicked, this,
            [this] { connectSerial(ui_->ports->currentText()); });
    connect(ui_->disconnectButton, &QPushButton::clicked, this, &SourcePanel::disconnectSerial);
    connect(ui_->clearAlarm, &QPushButton::clicked, this, [this] { host_.clearFault(); });
    connect(&host_, &LoopHost::snapshotReady, this, &SourcePanel::showSnapshot);
    refreshPorts();
}

SourcePanel::~SourcePanel() = default;

void SourcePanel::refreshPorts() {
    const QString current = ui_->ports->currentText();
    ui_->ports->clear();
    for (const auto& port : link::listSerialPorts())
        ui_->ports->addItem(QString::fromStdString(port));
    if (!current.isEmpty())
        ui_->ports->setCurrentText(current);
}

pipeline::CameraChoice SourcePanel::cameraChoice() const {
    pipeline::CameraChoice c;
    c.source = ui_->cameraRadio->isChecked()  ? pipeline::FeedKind::Camera
               : ui_->videoRadio->isChecked() ? pipeline::FeedKind::Recording
                                              : pipeline::FeedKind::Twin;
    c.index = ui_->cameraIndex->value();
    const QSize size = kResolutions[std::max(0, ui_->resolution->currentIndex())];
    c.width = size.width();
    c.height = size.height();
    c.fps = ui_->fps->value();
    c.videoPath = ui_->videoPath->text().toStdString();
    return c;
}

QString SourcePanel::calibrationFile() const {
    return ui_->calibrationPath->text();
}

QString SourcePanel::chosenPort() const {
    return ui_->ports->currentText().trimmed();
}

void SourcePanel::setCameraChoice(const pipeline::CameraChoice& c, const QString& calibration) {
    ui_->twinRadio->setChecked(c.source == pipeline::FeedKind::Twin);
    ui_->cameraRadio->setChecked(c.source == pipeline::FeedKind::Camera);
    ui_->videoRadio->setChecked(c.source == pipeline::FeedKind::Recording);
    ui_->cameraIndex->setValue(c.index);
    for (int i = 0; i < 3; ++i) {
        if (kResolutions[i] == QSize(c.width, c.height))
            ui_->resolution->setCurrentIndex(i);
    }
    ui_->fps->setValue(static_cast<int>(c.fps));
    ui_->videoPath->setText(QString::fromStdString(c.videoPath));
    ui_->calibrationPath->setText(calibration);
}

void SourcePanel::setCalibrationFile(const QString& calibrationFile) {
    ui_->calibrationPath->setText(calibrationFile);
}

void SourcePanel::applySource(const std::optional<vision::LevelReference>& level) {
    const pipeline::CameraChoice choice = cameraChoice();
    if (choice.source == pipeline::FeedKind::Twin) {
        const config::RigConfig rig = host_.rig();
        const pipeline::TwinAssets assets = host_.assets();
        const double speed = host_.twinSpeed();
        // The twin's camera is known exactly; a calibration named here (the wizard's, run on
        // the twin) is used instead, as it was when it was saved.
        vision::CameraCalibration calibration = assets.camera;
        const QString named = ui_->calibrationPath->text();
        if (!named.isEmpty()) {
            try {
                calibration =
                    vision::loadCameraCalibration(config::findDataFile(named.toStdString()));
            } catch (const std::exception& e) {
                emit problem(tr("Calibration %1 not used (%2): the twin's own camera instead")
                                 .arg(named, QString::fromUtf8(e.what())));
                ui_->calibrationPath->clear();
            }
        }
        host_.post([rig, assets, speed, calibration](pipeline::ControlLoop& loop) {
            loop.setFeed(pipeline::makeTwinFeed(rig, assets, speed));
            loop.setCalibration(calibration);
        });
        ui_->sourceState->setText(
            named.isEmpty() || ui_->calibrationPath->text().isEmpty()
                ? tr("digital twin")
                : tr("digital twin, calibration %1").arg(QFileInfo(named).fileName()));
        return;
    }
    std::string calibrationPath = ui_->calibrationPath->text().toStdString();
    // A recording made here says what it came from: shown, and its camera used unless the
    // operator names another calibration (and its level unless one is given).
    std::optional<vision::CameraCalibration> recorded;
    std::optional<vision::LevelReference> recordedLevel = level;
    showRecordingInfo(choice, calibrationPath.empty(), &recorded, &recordedLevel);
    if (calibrationPath.empty())
        calibrationPath = choice.source == pipeline::FeedKind::Camera ? "calib/c270.yml"
                                                                      : "calib/twin_camera.yml";
    ui_->sourceState->setText(tr("opening…"));
    // A camera can take seconds to open: neither the GUI nor the loop waits for it.
    const double captureLatencyS = host_.rig().cameraLatencyS.value_or(0.0);
    host_.runInBackground([choice, calibrationPath, recorded, level = recordedLevel,
                           captureLatencyS]() -> pipeline::LoopService::Request {
        try {
            auto calibration =
                recorded ? *recorded
                         : vision::loadCameraCalibration(config::findDataFile(calibrationPath));
            std::unique_ptr<pipeline::CaptureFeed> feed;
            if (choice.source == pipeline::FeedKind::Camera) {
                feed = std::make_unique<pipeline::CaptureFeed>(
                    "camera:" + std::to_string(choice.index), choice.width, choice.height,
                    choice.fps);
            } else {
                feed = std::make_unique<pipeline::CaptureFeed>(choice.videoPath);
            }
            feed->setCaptureLatencyS(captureLatencyS);
            if (feed->obtainedSize().area() > 0)
                calibration = calibration.scaledTo(feed->obtainedSize());
            // A request must be copyable; the feed moves into the loop exactly once.
            auto holder = std::make_shared<std::unique_ptr<pipeline::CaptureFeed>>(std::move(feed));
            return [holder, calibration, level](pipeline::ControlLoop& loop) {
                loop.setCalibration(calibration);
                loop.setFeed(std::move(*holder));
                if (level)
                    loop.setLevelReference(*level);
            };
        } catch (const std::exception& e) {
            return failure(e.what());
        }
    });
}

void SourcePanel::showRecordingInfo(const pipeline::CameraChoice& choice, bool useItsCamera,
                                    std::optional<vision::CameraCalibration>* calibration,
                                    std::optional<vision::LevelReference>* level) {
    ui_->recordingInfo->setVisible(false);
    if (choice.source != pipeline::FeedKind::Recording)
        return;
    try {
        const auto info = pipeline::recordingInfoBeside(choice.videoPath);
        if (!info)
            return;
        QString text = QString::fromStdString(pipeline::describeRecording(*info));
        if (useItsCamera && info->calibration) {
            *calibration = info->calibration;
            text += tr("\nPlayed with the calibration it was recorded with.");
        }
        if (!*level && info->levelReference)
            *level = info->levelReference;
        ui_->recordingInfo->setText(text);
    } catch (const std::exception& e) {
        ui_->recordingInfo->setText(
            tr("This recording's info file is unreadable (%1); played with the calibration above.")
                .arg(QString::fromUtf8(e.what())));
    }
    ui_->recordingInfo->setVisible(true);
}

QString SourcePanel::recordingInfoText() const {
    return ui_->recordingInfo->isHidden() ? QString() : ui_->recordingInfo->text();
}

void SourcePanel::connectSerial(const QString& port) {
    if (port.isEmpty()) {
        emit problem(tr("Choose a serial port first (Refresh lists them)."));
        return;
    }
    const rig::SerialRigOptions options = rig::SerialRigOptions::forRig(host_.rig());
    offeredMismatch_.clear();
    ui_->linkState->setText(tr("connecting to %1…").arg(port));
    ui_->connectButton->setEnabled(false);
    connecting_->store(true);
    const std::string name = port.toStdString();
    auto connecting = connecting_;
    // Opening waits for the Uno's reset (seconds): neither the GUI nor the loop waits for it.
    host_.runInBackground([name, options, connecting]() -> pipeline::LoopService::Request {
        auto serial = std::make_unique<rig::SerialRig>(name, options);
        if (!serial->activate()) {
            const std::string why = serial->health().lastError;
            serial->deactivate();
            return [connecting,
                    message = "cannot connect to " + name + ": " + why](pipeline::ControlLoop&) {
                connecting->store(false);
                throw std::runtime_error(message);
            };
        }
        auto holder = std::make_shared<std::unique_ptr<rig::Rig>>(std::move(serial));
        return [holder, connecting](pipeline::ControlLoop& loop) {
            loop.attachRig(std::move(*holder));
            connecting->store(false);  // the next snapshot shows the serial rig
        };
    });
}

void SourcePanel::disconnectSerial() {
    host_.post([](pipeline::ControlLoop& loop) { loop.detachRig(); });
    ui_->connectButton->setEnabled(true);
    ui_->disconnectButton->setEnabled(false);
}

void SourcePanel::showSnapshot(const SnapshotPtr& s) {
    ui_->sourceState->setText(QString::fromStdString(s->source));
    const bool serial = s->rigKind == rig::RigKind::Serial;
    if (!serial) {
        const bool connecting = connecting_->load();
        if (!connecting) {
            ui_->linkState->setText(s->rigName.empty() ? tr("not connected")
                                                       : tr("not connected (driving the twin)"));
        }
        ui_->connectButton->setEnabled(!connecting);
        ui_->disconnectButton->setEnabled(false);
        ui_->clearAlarm->setEnabled(false);
        ui_->firmwareVersion->setText("–");
        ui_->alarmState->setText(tr("none"));
        ui_->roundTrip->setText("–");
        return;
    }
    const rig::RigHealth& h = s->link;
    ui_->connectButton->setEnabled(false);
    ui_->disconnectButton->setEnabled(true);
    ui_->linkState->setText(h.connected ? tr("%1: connected, %2 sent, %3 missed, %4 refused in "
                                             "alarm")
                                              .arg(QString::fromStdString(s->rigName))
                                              .arg(h.setpointsSent)
                                              .arg(h.misses)
                                              .arg(h.refused)
                                        : tr("%1: %2 (retrying)")
                                              .arg(QString::fromStdString(s->rigName),
                                                   QString::fromStdString(h.lastError)));
    ui_->firmwareVersion->setText(QString::fromStdString(h.firmwareVersion));
    ui_->alarmState->setText(h.alarm ? tr("alarm %1").arg(h.alarm) : tr("none"));
    ui_->clearAlarm->setEnabled(h.alarm != 0);
    ui_->roundTrip->setText(tr("%1 ms").arg(h.roundTripS * 1000.0, 0, 'f', 1));
    if (!h.settingsMismatch.empty() && h.settingsMismatch != offeredMismatch_)
        offerSettingsWrite(h.settingsMismatch);
}

void SourcePanel::offerSettingsWrite(const std::vector<std::string>& mismatch) {
    offeredMismatch_ = mismatch;
    QStringList lines;
    for (const auto& line : mismatch)
        lines << QString::fromStdString(line);
    auto* box = new QMessageBox(
        QMessageBox::Question, tr("Firmware settings"),
        tr("The firmware's settings differ from the rig file:\n%1\n\nWrite the rig file's "
           "values to the firmware and store them?")
            .arg(lines.join("\n")),
        QMessageBox::Yes | QMessageBox::No, this);
    box->setObjectName("firmwareSettingsQuestion");
    box->setAttribute(Qt::WA_DeleteOnClose);
    connect(box, &QMessageBox::finished, this, [this](int answer) {
        if (answer != QMessageBox::Yes)
            return;
        host_.post([](pipeline::ControlLoop& loop) {
            if (auto* serial = dynamic_cast<rig::SerialRig*>(loop.attachedRig()))
                serial->writeExpectedSettings();
        });
    });
    showDialog(box);  // nothing waits for the answer
}

}  // namespace ballplate::gui
