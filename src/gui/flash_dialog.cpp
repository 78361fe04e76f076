#include "flash_dialog.hpp"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>

#include "ballplate/config/data_paths.hpp"
#include "ballplate/link/serial_port.hpp"
#include "ballplate/safety/supervised_flash.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "live_stop_dialogs.hpp"

namespace ballplate::gui {

FlashDialog::FlashDialog(QWidget* parent) : QDialog(parent) {
    setWindowTitle(tr("Flash firmware"));
    resize(640, 420);
    auto* layout = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    auto* portRow = new QHBoxLayout;
    port_ = new QComboBox;
    port_->setObjectName("flashPort");
    port_->setEditable(true);
    auto* refresh = new QPushButton(tr("&Refresh"));
    refresh->setObjectName("flashRefresh");
    refresh->setAutoDefault(false);
    portRow->addWidget(port_, 1);
    portRow->addWidget(refresh);
    form->addRow(tr("Port"), portRow);
    auto* hexRow = new QHBoxLayout;
    hex_ = new QLineEdit(QString::fromStdString(config::findDataFile(config::kShippedFirmwareHex)));
    hex_->setObjectName("flashHex");
    auto* browse = new QPushButton(tr("Browse…"));
    hexRow->addWidget(hex_);
    hexRow->addWidget(browse);
    form->addRow(tr("Program"), hexRow);
    layout->addLayout(form);
    auto* note = new QLabel(
        tr("Runs avrdude for an Uno (ATmega328P, its bootloader at 115200 baud), verifies, then "
           "checks the version the new firmware announces (%1 for the shipped program). If the "
           "board does not answer, press its reset button just before flashing.")
            .arg(QString::fromStdString(link::shippedFirmwareVersion())));
    note->setWordWrap(true);
    layout->addWidget(note);
    progress_ = new QProgressBar;
    progress_->setObjectName("flashProgress");
    progress_->setRange(0, 100);
    progress_->setValue(0);
    layout->addWidget(progress_);
    status_ = new QLabel;
    status_->setObjectName("flashStatus");
    status_->setWordWrap(true);
    layout->addWidget(status_);
    log_ = new QPlainTextEdit;
    log_->setReadOnly(true);
    log_->setObjectName("flashLog");
    layout->addWidget(log_, 1);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close);
    flash_ = buttons->addButton(tr("&Flash"), QDialogButtonBox::ActionRole);
    flash_->setObjectName("flashButton");
    layout->addWidget(buttons);
    connect(buttons, &QDialogButtonBox::rejected, this, &FlashDialog::reject);
    connect(flash_, &QPushButton::clicked, this, [this] { startFlash(); });
    connect(refresh, &QPushButton::clicked, this, &FlashDialog::refreshPorts);
    refreshPorts();
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString file =
            chooseFileToOpen(this, tr("Firmware"), hex_->text(), tr("Intel HEX (*.hex)"));
        if (!file.isEmpty())
            hex_->setText(file);
    });
}

void FlashDialog::refreshPorts() {
    const QString typed = port_->currentText();
    port_->clear();
    for (const std::string& p : link::listSerialPorts())
        port_->addItem(QString::fromStdString(p));
    if (port_->count() == 0) {
        port_->setEditText(typed);
        status_->setText(
            tr("No serial port found (/dev/ttyACM*, /dev/ttyUSB*): plug the Uno in "
               "by USB and press Refresh, or type its port."));
    } else {
        status_->setText(tr("%n serial port(s) found.", nullptr, port_->count()));
    }
}

FlashDialog::~FlashDialog() {
    join();
}

void FlashDialog::join() {
    if (worker_.joinable())
        worker_.join();
}

QString FlashDialog::startFlash(const QString& requested) {
    if (busy())
        return tr("already flashing");
    join();
    const QString port = requested.isEmpty() ? port_->currentText().trimmed() : requested;
    if (port.isEmpty()) {
        const QString refusal =
            port_->count() == 0
                ? tr("No serial port to flash: plug the Uno in by USB and press Refresh, or type "
                     "its port.")
                : tr("Choose the Uno's port first (Refresh lists them).");
        status_->setText(refusal);
        return refusal;
    }
    // A port another seat holds (the loop's connection, a commissioning run): the supervisor
    // says who and how to free it, rather than avrdude's "port busy".
    if (const std::string holder = safety::Supervisor::global().holderOf(port.toStdString());
        !holder.empty()) {
        const QString refusal =
            tr("%1 is held by the %2: disconnect it (Source → Disconnect) first")
                .arg(port, QString::fromStdString(holder));
        finish(false, refusal, {});
        return refusal;
    }
    link::FlashRequest request;
    request.port = port.toStdString();
    request.hexPath = hex_->text().trimmed().toStdString();
    request.syncAttempts = syncAttempts_;
    request.expectedVersion = request.hexPath == config::findDataFile(config::kShippedFirmwareHex)
                                  ? link::shippedFirmwareVersion()
                                  : std::string();
    progress_->setValue(0);
    log_->clear();
    status_->setText(tr("Flashing %1…").arg(port));
    flash_->setEnabled(false);
    finished_ = false;
    worker_ = std::thread([this, request] {
        QString message, log;
        bool ok = false;
        try {
            const safety::SupervisedFlash supervised =
                safety::flashOnSeat(request, [this](const link::FlashProgress& p) {
                    QMetaObject::invokeMethod(
                        this, [this, p] { showProgress(p); }, Qt::QueuedConnection);
                });
            const link::FlashResult& result = supervised.flash;
            ok = true;
            log = QString::fromStdString(result.log);
            message = tr("Flashed firmware %1 (protocol %2), %3 bytes, in %4 s")
                          .arg(QString::fromStdString(result.firmwareVersion))
                          .arg(result.protocolVersion)
                          .arg(result.bytes)
                          .arg(result.seconds, 0, 'f', 1);
            if (!supervised.stoppedDuring.empty())
                message +=
                    tr(" (STOP came during the flash and could not reach the board; the "
                       "new firmware started with the servos at neutral)");
        } catch (const std::exception& e) {
            message = QString::fromUtf8(e.what());
        } catch (...) {  // the thread's root
            message = tr("the flash stopped on an unknown error");
        }
        QMetaObject::invokeMethod(
            this, [this, ok, message, log] { finish(ok, message, log); }, Qt::QueuedConnection);
    });
    return {};
}

void FlashDialog::showProgress(const link::FlashProgress& p) {
    // Writing is the first half of the bar, verifying the second.
    const double base = p.phase == "verifying" ? 50.0 : 0.0;
    progress_->setValue(static_cast<int>(base + 50.0 * p.fraction));
    status_->setText(p.phase == "verifying" ? tr("Verifying…") : tr("Writing…"));
}

void FlashDialog::finish(bool ok, const QString& message, const QString& log) {
    finished_ = true;
    join();
    if (ok)
        progress_->setValue(100);
    status_->setText(message);
    status_->setStyleSheet(ok ? QString() : "color: #b00000; font-weight: bold;");
    if (!log.isEmpty())
        log_->setPlainText(log);
    flash_->setEnabled(true);
    emit flashed(ok, message);
}

QString FlashDialog::outcome() const {
    return status_->text();
}

int FlashDialog::progressPercent() const {
    return progress_->value();
}

void FlashDialog::reject() {
    if (busy()) {
        status_->setText(
            tr("Flashing: wait until avrdude is done (interrupting it can leave the "
               "board without a program)"));
        return;
    }
    QDialog::reject();
}

}  // namespace ballplate::gui
