#pragma once

#include <QDialog>
#include <atomic>
#include <memory>
#include <thread>

#include "ballplate/link/firmware_flasher.hpp"

class QComboBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;

namespace ballplate::gui {

/// Tools → Flash firmware: avrdude onto an Uno's bootloader in the background, with progress,
/// refused while another seat of the supervisor holds the port; the new firmware's version is
/// checked afterwards.
class FlashDialog : public QDialog {
    Q_OBJECT
  public:
    explicit FlashDialog(QWidget* parent = nullptr);
    ~FlashDialog() override;

    /// Starts flashing `port` (empty: the chosen one); returns the refusal, if any, at once.
    QString startFlash(const QString& port = {});
    /// True while avrdude or the version check runs.
    bool busy() const { return worker_.joinable() && !finished_; }
    /// The last outcome shown ("Flashed firmware 1.0.1 …" or the error).
    QString outcome() const;
    /// The progress bar's value, 0–100.
    int progressPercent() const;
    /// The options avrdude gets, beyond the port and the hex (tests pass "attempts").
    void setSyncAttempts(int attempts) { syncAttempts_ = attempts; }

  signals:
    /// Flashing ended: `ok`, and the message shown.
    void flashed(bool ok, QString message);

  protected:
    void reject() override;  // closing waits for nothing, but not while avrdude writes

  private:
    // Lists the serial ports again; with none, says how to get one.
    void refreshPorts();
    void showProgress(const link::FlashProgress& progress);
    void finish(bool ok, const QString& message, const QString& log);
    void join();

    QComboBox* port_ = nullptr;
    QLineEdit* hex_ = nullptr;
    QProgressBar* progress_ = nullptr;
    QLabel* status_ = nullptr;
    QPlainTextEdit* log_ = nullptr;
    QPushButton* flash_ = nullptr;
    std::thread worker_;
    std::atomic<bool> finished_{false};
    int syncAttempts_ = 0;
};

}  // namespace ballplate::gui
