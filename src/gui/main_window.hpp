#pragma once

#include <QLabel>
#include <QMainWindow>
#include <memory>

#include "ballplate/pipeline/profile.hpp"
#include "loop_host.hpp"

namespace ballplate::gui {

class SourcePanel;
class CameraPanel;
class TopViewPanel;
class DetectionPanel;
class ManualPanel;
class ControlPanel;
class TuningPanel;
class PlotsPanel;
class ProfileActions;
class RecordingControl;

/// How the window starts.
struct GuiOptions {
    double twinSpeed = 1.0;  ///< 1 real time; tests run faster
    QString sessionFile;     ///< the last session's profile (empty: the user's config folder)
    bool restoreSession = true;
    QString rigFile;  ///< the rig file the window was started on, for recordings' info
};

/// The operator's window: assembles the panels around the loop host, the menus (profiles,
/// recording, calibration), and the status bar. Closing levels the plate, stops the link and
/// the camera, and saves the session.
class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    MainWindow(const config::RigConfig& rig, const pipeline::TwinAssets& assets,
               const GuiOptions& options, QWidget* parent = nullptr);
    ~MainWindow() override;

    LoopHost& host() { return *host_; }
    SourcePanel* sourcePanel() const { return source_; }
    CameraPanel* cameraPanel() const { return camera_; }
    TopViewPanel* topViewPanel() const { return topView_; }
    DetectionPanel* detectionPanel() const { return detection_; }
    ManualPanel* manualPanel() const { return manual_; }
    ControlPanel* controlPanel() const { return control_; }
    PlotsPanel* plotsPanel() const { return plots_; }
    TuningPanel* tuningPanel() const { return tuning_; }
    class LogPanel* logPanel() const {
        return log_;
    }

    /// The profile of everything on show now.
    pipeline::Profile currentProfile() const;
    /// Loads a profile; on a bad file shows why, keeps the current settings and returns false.
    bool loadProfileFile(const QString& path);
    bool saveProfileFile(const QString& path);
    /// Starts recording telemetry to `csvPath` (and the raw frames to `videoPath` if not empty).
    bool startRecording(const QString& csvPath, const QString& videoPath);
    void stopRecording();
    /// Streams every tick as JSON over UDP to "host:port" (PlotJuggler's UDP server); false,
    /// with the reason shown, if the target is not one.
    bool startStreaming(const QString& target);
    void stopStreaming();
    /// Takes the fixed setpoint from JSON datagrams ({"x_m": …, "y_m": …}) arriving on UDP at
    /// "[host:]port" (127.0.0.1 unless a host is given); false, with the reason shown, if the
    /// address is not one or is taken.
    bool startListening(const QString& address);
    /// The operator's own setpoint again.
    void stopListening();
    /// Opens the calibration wizard (non-modal); returns it.
    class CalibrationWizard* openCalibrationWizard();
    /// Opens Tools → Flash firmware (non-modal); returns it.
    class FlashDialog* openFlashDialog();
    /// Tools → Commission the rig (on a twin of a twin file).
    class CommissionDialog* openCommissionDialog();
    /// The last message shown to the operator (for tests and the log).
    QString lastMessage() const { return lastMessage_; }
    /// View → Reset layout: every panel docked and shown where the default layout has it,
    /// sized for the window as it is now.
    void resetLayout();
    /// The E-stop (the toolbar's Stop, Esc, Space, Tools → Stop the plate).
    void emergencyStop();
    /// What the status bar says the loop is doing: Level, Manual, Balance, Stopped or Alarm.
    QString modeText() const;
    /// The mode selector in the safety bar.
    class ModeSelector* modeSelector() const {
        return modes_;
    }
    /// The banner's text while a fault or alarm holds the plate (empty when hidden).
    QString faultText() const;

  protected:
    void closeEvent(QCloseEvent* event) override;
    void showEvent(QShowEvent* event) override;
    // Esc stops the plate whatever has the focus; Space too, unless a text field or a dialog
    // should have it (stopKeysText says the rule).
    bool eventFilter(QObject* watched, QEvent* event) override;
    // The stop keys' rule, for Help and people.
    static QString stopKeysText();
    /// Help → Keyboard shortcuts: the stop keys, jogging, files, and how fields apply.
    static QString shortcutsText();
    /// Help → About: this build's version, the firmware and protocol it ships, what built it.
    static QString aboutText();
    // Whether `widget` is this window, one of its menus or one of its dialogs.
    bool isOurs(const QWidget* widget) const;
    // Whether `widget` takes typed text, so Space must type there rather than stop.
    static bool isTextEntry(const QWidget* widget);

  private:
    // Docks the panels round the camera (main_window_layout.cpp, with the layout's sizing).
    void buildDocks();
    void buildMenus();
    void buildSafetyBar();
    void keepDockTabsWhole();
    // Docks each panel where the default layout has it (one side column or two, by the
    // window's width), as tabs.
    void arrangeDocks();
    void sizeDocksForTheWindow();
    void showFault(const SnapshotPtr& snapshot);
    void announceBall(const SnapshotPtr& snapshot);
    void showStatus(const SnapshotPtr& snapshot);
    void tell(const QString& message, bool warn);
    QString sessionFile() const;

    GuiOptions options_;
    std::unique_ptr<LoopHost> host_;
    SourcePanel* source_ = nullptr;
    CameraPanel* camera_ = nullptr;
    TopViewPanel* topView_ = nullptr;
    DetectionPanel* detection_ = nullptr;
    ManualPanel* manual_ = nullptr;
    ControlPanel* control_ = nullptr;
    TuningPanel* tuning_ = nullptr;
    PlotsPanel* plots_ = nullptr;
    class LogPanel* log_ = nullptr;
    QLabel* fpsLabel_ = nullptr;
    QLabel* latencyLabel_ = nullptr;
    QLabel* ballLabel_ = nullptr;
    QLabel* plateLabel_ = nullptr;
    QLabel* linkLabel_ = nullptr;
    QLabel* recordLabel_ = nullptr;
    QLabel* streamLabel_ = nullptr;
    QString streamTarget_ = "127.0.0.1:9870";
    QLabel* setpointsLabel_ = nullptr;
    QString listenAddress_ = "127.0.0.1:9871";
    QLabel* modeLabel_ = nullptr;
    class ModeSelector* modes_ = nullptr;
    QLabel* faultBanner_ = nullptr;
    QAction* faultAction_ = nullptr;  // the banner's place in the safety bar
    QAction* stopAction_ = nullptr;
    QAction* clearAction_ = nullptr;
    std::string shownFault_;
    bool ballWasFound_ = false;
    bool ballWasOnPlate_ = true;
    std::unique_ptr<ProfileActions> profiles_;
    std::unique_ptr<RecordingControl> recording_;
    QString lastMessage_;
    bool closed_ = false;
    bool restoredLayout_ = false;  // the operator's saved layout was put back
    bool layoutSized_ = false;
};

}  // namespace ballplate::gui
