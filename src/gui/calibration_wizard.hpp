#pragma once

#include <QWizard>
#include <memory>
#include <optional>

#include "ballplate/vision/calibration_session.hpp"
#include "loop_host.hpp"

class QLabel;
class QTableWidget;
class QLineEdit;
class QCheckBox;

namespace ballplate::gui {

class ImageView;

/// Camera calibration step by step over the core's CalibrationSession: print the board, capture
/// views (automatically when the board is still and new), see coverage and per-view errors,
/// drop the worst, compute, save to calib/ and load into the running pipeline. On the twin the
/// camera sees a printed board moved by hand, so it works without a camera.
class CalibrationWizard : public QWizard {
    Q_OBJECT
  public:
    enum PageId { BoardPage, CapturePage, ResultPage, SavePage };

    explicit CalibrationWizard(LoopHost& host, QWidget* parent = nullptr);
    ~CalibrationWizard() override;

    /// Views needed before computing is allowed (the session needs at least 4).
    static constexpr int kMinimumViews = 8;

    const vision::CalibrationSession* session() const { return session_.get(); }
    const std::optional<vision::CameraCalibration>& result() const { return result_; }
    /// Computes from the kept views (again) and shows the result.
    void compute();
    /// Drops the view with the largest error and computes again.
    void removeWorst();
    /// Keeps the frame on show now (the capture page's "Capture now").
    void captureNow();
    /// Where the calibration will be saved.
    QString savePath() const;
    void setSavePath(const QString& path);

    void done(int result) override;

  signals:
    /// The calibration saved at `path` is the one the loop uses from now on.
    void calibrationInUse(QString path);

  private:
    QWizardPage* makeBoardPage();
    QWizardPage* makeCapturePage();
    QWizardPage* makeResultPage();
    QWizardPage* makeSavePage();
    void showSnapshot(const SnapshotPtr& snapshot);
    void report(vision::CaptureVerdict verdict);
    void showCoverage();
    void showResult();
    bool save();

    LoopHost& host_;
    pipeline::LoopSettings settingsBefore_;
    std::unique_ptr<vision::CalibrationSession> session_;
    std::optional<vision::CameraCalibration> result_;
    SnapshotPtr lastFrame_;
    unsigned long long lastTick_ = 0;
    ImageView* live_ = nullptr;
    QLabel* coverage_ = nullptr;
    QLabel* captureState_ = nullptr;
    QCheckBox* autoCapture_ = nullptr;
    QCheckBox* handHeld_ = nullptr;
    QLabel* resultText_ = nullptr;
    QTableWidget* views_ = nullptr;
    QLineEdit* savePath_ = nullptr;
    QCheckBox* useNow_ = nullptr;
};

}  // namespace ballplate::gui
