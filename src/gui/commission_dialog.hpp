#pragma once

#include <QDialog>
#include <QString>
#include <array>
#include <atomic>
#include <memory>
#include <optional>
#include <thread>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/config/rig_config.hpp"
#include "ballplate/pipeline/twin_setup.hpp"

class QCheckBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QPushButton;

namespace ballplate::gui {

/// Tools → Commission the rig: runs the chosen commissioning steps on a twin (its parameters
/// from a twin file, standing in for an unknown rig) in the background, step by step, shows
/// what each found, and writes the rig file and a twin file to the user's calib folder only
/// when the operator asks and every step ran.
class CommissionDialog : public QDialog {
    Q_OBJECT
  public:
    CommissionDialog(const config::RigConfig& rig, const pipeline::TwinAssets& assets,
                     QWidget* parent = nullptr);
    ~CommissionDialog() override;

    /// Starts the ticked steps; the refusal, if any, at once.
    QString start();
    /// True while the steps run.
    bool busy() const { return worker_.joinable() && !finished_; }
    /// The last run's report, once it ended.
    const std::optional<commission::CommissionReport>& report() const { return report_; }
    /// Writes what the last run found to `rigPath` (the old file kept as .bak) and `twinPath`;
    /// the outcome shown, or the refusal.
    QString writeFiles(const QString& rigPath, const QString& twinPath);
    /// What the status line says.
    QString status() const;

  signals:
    /// A run ended; `ok` when every step ran.
    void finished(bool ok, QString message);

  protected:
    void reject() override;  // closing asks a running commissioning to stop first

  private:
    std::vector<commission::Step> chosenSteps() const;
    void showStep(commission::Step step);
    void finish(const commission::CommissionReport& report, const QString& error);
    void join();

    config::RigConfig rig_;
    pipeline::TwinAssets assets_;
    std::array<QCheckBox*, 5> steps_{};
    QCheckBox* acceptFix_ = nullptr;
    QLineEdit* twinFile_ = nullptr;
    QLabel* status_ = nullptr;
    QPlainTextEdit* log_ = nullptr;
    QPushButton* run_ = nullptr;
    QPushButton* write_ = nullptr;
    std::thread worker_;
    std::atomic<bool> finished_{false};
    std::atomic<bool> stopRequested_{false};
    std::optional<commission::CommissionReport> report_;
};

}  // namespace ballplate::gui
