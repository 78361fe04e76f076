#pragma once

#include <QWidget>
#include <atomic>
#include <memory>

#include "ballplate/pipeline/profile.hpp"
#include "ballplate/vision/level_reference.hpp"
#include "loop_host.hpp"

namespace Ui {
class SourcePanel;
}

namespace ballplate::gui {

/// Where frames come from (twin, camera, video) and the serial link to the firmware.
class SourcePanel : public QWidget {
    Q_OBJECT
  public:
    SourcePanel(LoopHost& host, QWidget* parent = nullptr);
    ~SourcePanel() override;

    /// The camera choice and calibration file, for profiles.
    pipeline::CameraChoice cameraChoice() const;
    QString calibrationFile() const;
    /// The serial port chosen (connected or not).
    QString chosenPort() const;
    /// Shows a choice from a profile (and uses it if it differs from the running one).
    void setCameraChoice(const pipeline::CameraChoice& choice, const QString& calibrationFile);
    /// Names the calibration the loop already uses (the wizard's), so profiles keep it.
    void setCalibrationFile(const QString& calibrationFile);
    /// Switches the loop to the chosen source (opening a camera happens off both threads), with
    /// the level reference saved for that camera if there is one.
    void applySource(const std::optional<vision::LevelReference>& level = std::nullopt);
    /// Opens the serial rig on the chosen port in the background, then hands it to the loop.
    void connectSerial(const QString& port);
    void disconnectSerial();
    /// What the playing recording's info file says (empty when none is shown).
    QString recordingInfoText() const;

  signals:
    /// A choice of source failed, with the reason.
    void problem(QString message);

  private:
    void showSnapshot(const SnapshotPtr& snapshot);
    void refreshPorts();
    // Shows the info beside a chosen recording; takes its camera (when `useItsCamera`) and
    // its level (when `level` is empty).
    void showRecordingInfo(const pipeline::CameraChoice& choice, bool useItsCamera,
                           std::optional<vision::CameraCalibration>* calibration,
                           std::optional<vision::LevelReference>* level);

    LoopHost& host_;
    std::unique_ptr<Ui::SourcePanel> ui_;
    // Set while a port is being opened in the background; cleared on the loop's thread once
    // the rig is attached or the attempt failed.
    std::shared_ptr<std::atomic<bool>> connecting_ = std::make_shared<std::atomic<bool>>(false);
    // The firmware settings that differ from the rig file, as last offered to the operator
    // (so each difference is asked about once per connection).
    std::vector<std::string> offeredMismatch_;
    void offerSettingsWrite(const std::vector<std::string>& mismatch);
};

}  // namespace ballplate::gui
