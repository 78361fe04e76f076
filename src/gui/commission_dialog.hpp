#pragma once

#include <QDialog>
#include <QString>
#include <array>
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/profile.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "ballplate/vision/level_reference.hpp"

class QCheckBox;
class QMessageBox;

namespace Ui {
class CommissionDialog;
}

namespace ballplate::gui {

/// What the window has chosen for a real rig: the Source panel's port, camera and calibration,
/// the level reference captured, and whether the window's loop is using the camera now (the
/// supervisor knows who holds the port).
struct RealRigChoice {
    QString port;
    pipeline::CameraChoice camera;
    QString calibrationFile;
    std::optional<vision::LevelReference> level;
    bool loopHoldsTheCamera = false;
};

/// Tools → Commission the rig: runs the chosen commissioning steps in the background — on a twin
/// (its parameters from a twin file, standing in for an unknown rig) or on the real rig through
/// the serial port and camera chosen in the Source panel — step by step, shows what each found,
/// and writes the rig file and a twin file only when the operator asks and every step ran.
class CommissionDialog : public QDialog {
    Q_OBJECT
  public:
    CommissionDialog(const config::RigConfig& rig, const pipeline::TwinAssets& assets,
                     std::function<RealRigChoice()> realRig, QWidget* parent = nullptr);
    ~CommissionDialog() override;

    /// Starts the ticked steps; the refusal, if any, at once.
    QString start();
    /// True while the steps run.
    bool busy() const { return worker_.joinable() && !finished_; }
    /// The last run's report, once it ended.
    const std::optional<commission::CommissionReport>& report() const { return report_; }
    /// Writes what the last run found to `rigPath` (the old file kept as .bak) and `twinPath`
    /// — or, after a run the servo check stopped with a fix, that corrected rig file alone;
    /// the outcome shown, or the refusal.
    QString writeFiles(const QString& rigPath, const QString& twinPath);
    /// What the status line says.
    QString status() const;
    /// Commission the real rig (true) or a twin (false).
    void useRealRig(bool real);
    /// The question the run waits on the operator for (empty: none).
    QString pendingQuestion() const;
    /// Answers it (true: done, go on; false: stop the run).
    void answer(bool goOn);
    /// The Stop button: the run ends at its next camera frame, the plate commanded level.
    void stop();

  signals:
    /// A run ended; `ok` when every step ran.
    void finished(bool ok, QString message);
    /// How the running step goes ("Running step 2 of 3, Level: 1 of 7 done, at most 9 s left").
    void progressed(QString text);

  protected:
    void reject() override;  // closing asks a running commissioning to stop first

  private:
    std::vector<commission::Step> chosenSteps() const;
    // The last run stopped at a wiring finding whose corrected rig file can be written.
    bool wiringFixOnly() const;
    void showStep(commission::Step step);
    void showProgress(commission::Step step, int done, int planned, double elapsedS);
    void finish(const commission::CommissionReport& report, const QString& error);
    void join();
    void runOnTwin(const std::vector<commission::Step>& steps, const twin::TwinParams& truth,
                   bool acceptFix);
    void runOnRealRig(const std::vector<commission::Step>& steps, const RealRigChoice& choice,
                      safety::Seat& seat);
    // Asks the operator from the worker; waits for answer() or a stop.
    bool ask(const QString& question);
    void deliver(const commission::CommissionReport& report, const QString& error);
    // Shows each step as it starts and stops the run when asked to.
    void followRun(commission::Operator& person);

    std::unique_ptr<Ui::CommissionDialog> ui_;
    config::RigConfig rig_;
    pipeline::TwinAssets assets_;
    std::array<QCheckBox*, 5> steps_{};  // the form's, in commission::allSteps() order
    std::function<RealRigChoice()> realRig_;
    std::thread worker_;
    std::atomic<bool> finished_{false};
    std::atomic<bool> stopRequested_{false};
    std::optional<commission::CommissionReport> report_;
    mutable std::mutex askMutex_;
    std::condition_variable asked_;
    QString question_;            // what the worker waits on the operator for
    std::optional<bool> answer_;  // the operator's answer to it
    QMessageBox* questionBox_ = nullptr;
};

}  // namespace ballplate::gui
