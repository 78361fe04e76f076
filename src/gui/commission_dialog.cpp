#include "commission_dialog.hpp"

#include <QCheckBox>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <nlohmann/json.hpp>

#include "ballplate/commission/on_the_twin.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/data_paths.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/pipeline/capture_feed.hpp"
#include "ballplate/rig/serial_rig.hpp"
#include "ballplate/safety/supervisor.hpp"
#include "live_stop_dialogs.hpp"
#include "ui_commission_dialog.h"
#include "user_files.hpp"

namespace ballplate::gui {
namespace {

QString number(double value, int decimals) {
    return QString::number(value, 'f', decimals);
}

// What `step` found, in the units operators use.
QStringList stepSummary(commission::Step step, const commission::CommissionReport& r) {
    QStringList lines;
    if (step == commission::Step::ServoCheck && r.servoCheck) {
        lines << (r.servoCheck->allRight()
                      ? QObject::tr("Servos: each channel moves its own servo the right way")
                      : QObject::tr("Servos: %1")
                            .arg(QString::fromStdString(
                                nlohmann::json(r.servoCheck->findings).dump())));
    }
    if (step == commission::Step::Level && r.level) {
        // The residual against what the pulses can do: each servo's pulse is rounded by up to
        // half a PCA9685 step, and three such roundings can add up to one step's tilt.
        const double boundDeg = r.level->pwmStepTiltDeg;
        lines << QObject::tr(
                     "Level: %1° off at the start, %2° after %3 corrections (%4 the %5° "
                     "the PCA9685's steps allow); trims %6°, %7°, %8°")
                     .arg(number(r.level->initialTiltDeg, 2), number(r.level->residualTiltDeg, 2))
                     .arg(r.level->iterations)
                     .arg(r.level->residualTiltDeg <= boundDeg + 1e-9 ? QObject::tr("within")
                                                                      : QObject::tr("beyond"))
                     .arg(number(boundDeg, 2))
                     .arg(number(r.level->correctionDeg[0], 2),
                          number(r.level->correctionDeg[1], 2),
                          number(r.level->correctionDeg[2], 2));
    }
    if (step == commission::Step::ServoMaps && r.maps) {
        for (int leg = 0; leg < 3; ++leg) {
            lines << QObject::tr(
                         "Servo %1: %2 µs level, %3 µs/°, fit %4 → %5 µs RMS, play %6° "
                         "(backlash %7° for the rig file)")
                         .arg(leg + 1)
                         .arg(number(r.maps->levelPulseUs[leg], 1),
                              number(r.maps->usPerDeg[leg], 3),
                              number(r.maps->residualBeforeUs[leg], 1),
                              number(r.maps->residualAfterUs[leg], 1),
                              number(r.maps->playDeg[leg], 2),
                              number(r.maps->fitted.servos[leg].backlashDeg, 2));
        }
    }
    if (step == commission::Step::Timing && r.timing) {
        lines << QObject::tr(
                     "Timing: %1 ms command → frame (%2 ms to motion, %3 ms camera%4), "
                     "servos %5°/s, %6 fps ± %7 ms")
                     .arg(number(1000 * r.timing->endToEndS, 1),
                          number(1000 * r.timing->actuatorDeadTimeS, 1),
                          number(1000 * r.timing->cameraLatencyS, 1),
                          r.timing->fromFrameTimestamps ? QObject::tr(", from frame stamps")
                                                        : QString(),
                          number(r.timing->slewDegPerS, 0),
                          number(1.0 / r.timing->frameIntervalS, 1),
                          number(1000 * r.timing->frameJitterS, 1));
    }
    if (step == commission::Step::Ball && r.ball) {
        lines << QObject::tr("Ball: rolling fraction %1 (3/5 hollow, 5/7 solid), damping %2 /s")
                     .arg(number(r.ball->rollingFraction, 3), number(r.ball->dampingPerS, 2));
    }
    return lines;
}

// The whole report, step by step.
QString summary(const commission::CommissionReport& r) {
    QStringList lines;
    for (const commission::Step step : commission::allSteps())
        lines << stepSummary(step, r);
    lines << QObject::tr("Took %1 s of rig time").arg(number(r.durationS, 1));
    return lines.join("\n");
}

}  // namespace

CommissionDialog::CommissionDialog(const config::RigConfig& rig, const pipeline::TwinAssets& assets,
                                   std::function<RealRigChoice()> realRig, QWidget* parent)
    : QDialog(parent),
      ui_(std::make_unique<Ui::CommissionDialog>()),
      rig_(rig),
      assets_(assets),
      realRig_(std::move(realRig)) {
    ui_->setupUi(this);
    steps_ = {ui_->commissionStep_servos, ui_->commissionStep_level, ui_->commissionStep_maps,
              ui_->commissionStep_timing, ui_->commissionStep_ball};
    connect(ui_->closeButton, &QPushButton::clicked, this, &CommissionDialog::reject);
    connect(ui_->commissionStop, &QPushButton::clicked, this, &CommissionDialog::stop);
    connect(ui_->commissionRun, &QPushButton::clicked, this, [this] {
        if (const QString refusal = start(); !refusal.isEmpty())
            ui_->commissionStatus->setText(refusal);
    });
    connect(ui_->commissionWrite, &QPushButton::clicked, this, [this] {
        const QString rigPath = chooseFileToSave(
            this, tr("Rig file"), proposedUserFile("calib", "rig.json"), tr("JSON (*.json)"));
        if (rigPath.isEmpty())
            return;
        const QString twinPath =
            wiringFixOnly()
                ? QString()
                : chooseFileToSave(this, tr("Twin file"), proposedUserFile("calib", "twin.json"),
                                   tr("JSON (*.json)"));
        ui_->commissionStatus->setText(writeFiles(rigPath, twinPath));
    });
    connect(ui_->browseTwinFile, &QPushButton::clicked, this, [this] {
        const QString file = chooseFileToOpen(this, tr("Twin file"),
                                              ui_->commissionTwinFile->text(), tr("JSON (*.json)"));
        if (!file.isEmpty())
            ui_->commissionTwinFile->setText(file);
    });
}

CommissionDialog::~CommissionDialog() {
    stopRequested_ = true;
    asked_.notify_all();
    join();
}

void CommissionDialog::join() {
    if (worker_.joinable())
        worker_.join();
}

std::vector<commission::Step> CommissionDialog::chosenSteps() const {
    std::vector<commission::Step> chosen;
    const auto all = commission::allSteps();
    for (std::size_t i = 0; i < all.size(); ++i) {
        if (steps_[i]->isChecked())
            chosen.push_back(all[i]);
    }
    return chosen;
}

QString CommissionDialog::start() {
    if (busy())
        return tr("already commissioning");
    join();
    const std::vector<commission::Step> steps = chosenSteps();
    if (steps.empty())
        return tr("tick at least one step");
    RealRigChoice real;
    std::shared_ptr<safety::Seat> seat;
    twin::TwinParams truth = assets_.twin;
    if (ui_->commissionOnRig->isChecked()) {
        real = realRig_ ? realRig_() : RealRigChoice{};
        if (real.loopHoldsTheCamera)
            return tr(
                "the window is using the camera: switch it to the digital twin (Source panel) "
                "first");
        if (real.port.isEmpty())
            return tr("choose the rig's serial port in the Source panel first");
        try {
            // The supervisor's seat, claimed before the port opens: no other seat takes the
            // port meanwhile, and the window's STOP, Esc and every fault reach this run.
            seat =
                safety::Supervisor::global().openOnPort("commissioning", real.port.toStdString());
        } catch (const safety::PortHeld& e) {
            return QString::fromUtf8(e.what());
        }
        if (!real.level)
            return tr(
                "capture the level reference first (level the plate with a spirit level, "
                "then Manual tilt → This is level)");
    } else {
        try {
            if (!ui_->commissionTwinFile->text().trimmed().isEmpty())
                truth = twin::loadTwinParamsFile(
                    ui_->commissionTwinFile->text().trimmed().toStdString());
        } catch (const std::exception& e) {
            return QString::fromUtf8(e.what());
        }
    }
    report_.reset();
    ui_->commissionWrite->setEnabled(false);
    ui_->commissionRun->setEnabled(false);
    ui_->commissionStop->setEnabled(true);
    ui_->commissionLog->clear();
    ui_->commissionStatus->setStyleSheet({});
    ui_->commissionStatus->setText(tr("Commissioning…"));
    finished_ = false;
    stopRequested_ = false;
    const bool acceptFix = ui_->commissionAcceptFix->isChecked();
    const bool onRig = ui_->commissionOnRig->isChecked();
    worker_ = std::thread([this, steps, truth, acceptFix, onRig, real, seat] {
        if (onRig)
            runOnRealRig(steps, real, *seat);
        else
            runOnTwin(steps, truth, acceptFix);
    });
    return {};
}

void CommissionDialog::deliver(const commission::CommissionReport& report, const QString& error) {
    QMetaObject::invokeMethod(
        this, [this, report, error] { finish(report, error); }, Qt::QueuedConnection);
}

void CommissionDialog::followRun(commission::Operator& person) {
    person.stepStarts = [this](commission::Step step) {
        QMetaObject::invokeMethod(
            this, [this, step] { showStep(step); }, Qt::QueuedConnection);
    };
    person.stepEnds = [this](commission::Step step, const commission::CommissionReport& soFar) {
        const QString found = stepSummary(step, soFar).join("\n");
        QMetaObject::invokeMethod(
            this, [this, found] { ui_->commissionLog->appendPlainText(found); },
            Qt::QueuedConnection);
    };
    person.progress = [this](commission::Step step, int done, int planned, double elapsedS) {
        QMetaObject::invokeMethod(
            this,
            [this, step, done, planned, elapsedS] { showProgress(step, done, planned, elapsedS); },
            Qt::QueuedConnection);
    };
    person.wantsToStop = [this] { return stopRequested_.load(); };
}

void CommissionDialog::showProgress(commission::Step step, int done, int planned, double elapsedS) {
    if (!busy() || stopRequested_)
        return;
    const auto all = commission::allSteps();
    const auto at = std::find(all.begin(), all.end(), step) - all.begin();
    const std::vector<commission::Step> chosen = chosenSteps();
    const auto nth = std::find(chosen.begin(), chosen.end(), step) - chosen.begin() + 1;
    QString text = tr("Running step %1 of %2, %3: %4 of %5 done")
                       .arg(nth)
                       .arg(chosen.size())
                       .arg(steps_[at]->text().section(':', 0, 0))  // "Timing", not its details
                       .arg(done)
                       .arg(planned);
    // The time left from this step's own pace so far; the level's corrections stop as soon as
    // it is level, so its figure is an upper bound.
    if (done > 0 && done < planned)
        text +=
            (step == commission::Step::Level ? tr(", at most %1 s left") : tr(", about %1 s left"))
                .arg(qRound(elapsedS / done * (planned - done)));
    ui_->commissionStatus->setText(text);
    emit progressed(text);
}

void CommissionDialog::runOnTwin(const std::vector<commission::Step>& steps,
                                 const twin::TwinParams& truth, bool acceptFix) {
    commission::CommissionReport report;
    QString error;
    try {
        pipeline::TwinFeed feed(rig_, truth, assets_.board, assets_.camera, 0.0);
        commission::PlateProbe probe(feed, feed.rig(), rig_, assets_.board, assets_.camera,
                                     feed.levelReference());
        commission::Operator person = commission::operatorOnTheTwin(feed, acceptFix);
        followRun(person);
        report =
            commission::commissionRig(probe, rig_, steps, feed.rig().health().roundTripS, person);
    } catch (const std::exception& e) {
        error = QString::fromUtf8(e.what());
    } catch (...) {  // the thread's root
        error = tr("commissioning stopped on an unknown error");
    }
    deliver(report, error);
}

void CommissionDialog::runOnRealRig(const std::vector<commission::Step>& steps,
                                    const RealRigChoice& choice, safety::Seat& seat) {
    commission::CommissionReport report;
    QString error;
    try {
        // The camera first: if it cannot open, the rig is never touched.
        pipeline::CaptureFeed camera("camera:" + std::to_string(choice.camera.index),
                                     choice.camera.width, choice.camera.height, choice.camera.fps);
        const QString calibration = choice.calibrationFile.isEmpty()
                                        ? QStringLiteral("calib/c270.yml")
                                        : choice.calibrationFile;
        const vision::CameraCalibration lens =
            vision::loadCameraCalibration(config::findDataFile(calibration.toStdString()))
                .scaledTo(camera.obtainedSize());
        auto held = std::make_shared<rig::SerialRig>(choice.port.toStdString(),
                                                     rig::SerialRigOptions::forRig(rig_));
        rig::SerialRig& serial = *held;
        if (!serial.activate())
            throw config::ConfigError(serial.name() + ": " + serial.health().lastError);
        seat.hold(held);
        commission::PlateProbe probe(camera, serial, rig_, assets_.board, lens, *choice.level);
        commission::Operator person;
        person.takeBallOff = [this] { return ask(tr("Take the ball off the plate.")); };
        person.placeBallAtCentre = [this] {
            return ask(tr("Put the ball at rest at the centre of the plate."));
        };
        // No servo fix is taken (Operator's default): the firmware's channels cannot change
        // under a running link, so a wiring finding stops the run, for the file to be corrected
        // and the firmware to match it.
        followRun(person);
        report = commission::commissionOnSeat(seat, probe, rig_, steps, serial.health().roundTripS,
                                              person);
        seat.release();
        serial.deactivate();
    } catch (const std::exception& e) {
        error = QString::fromUtf8(e.what());
    } catch (...) {  // the thread's root
        error = tr("commissioning stopped on an unknown error");
    }
    deliver(report, error);
}

bool CommissionDialog::ask(const QString& question) {
    std::unique_lock<std::mutex> lock(askMutex_);
    question_ = question;
    answer_.reset();
    QMetaObject::invokeMethod(
        this,
        [this, question] {
            ui_->commissionStatus->setText(question);
            questionBox_ = new QMessageBox(QMessageBox::Question, tr("Commission the rig"),
                                           question, QMessageBox::Ok | QMessageBox::Cancel, this);
            questionBox_->setAttribute(Qt::WA_DeleteOnClose);
            connect(questionBox_, &QMessageBox::finished, this,
                    [this](int result) { answer(result == QMessageBox::Ok); });
            showDialog(questionBox_);
        },
        Qt::QueuedConnection);
    asked_.wait(lock, [this] { return answer_.has_value() || stopRequested_.load(); });
    question_.clear();
    return answer_.value_or(false);
}

QString CommissionDialog::pendingQuestion() const {
    std::lock_guard<std::mutex> lock(askMutex_);
    return question_;
}

void CommissionDialog::answer(bool goOn) {
    {
        std::lock_guard<std::mutex> lock(askMutex_);
        if (question_.isEmpty())
            return;
        answer_ = goOn;
    }
    asked_.notify_all();
    if (questionBox_) {
        QMessageBox* box = questionBox_;
        questionBox_ = nullptr;
        box->disconnect(this);
        box->close();
    }
}

void CommissionDialog::useRealRig(bool real) {
    (real ? ui_->commissionOnRig : ui_->commissionOnTwin)->setChecked(true);
}

void CommissionDialog::showStep(commission::Step step) {
    const auto all = commission::allSteps();
    const auto at = std::find(all.begin(), all.end(), step) - all.begin();
    ui_->commissionStatus->setText(tr("Running: %1…").arg(steps_[at]->text()));
    ui_->commissionLog->appendPlainText(
        tr("%1…").arg(QString::fromStdString(commission::stepName(step))));
}

void CommissionDialog::finish(const commission::CommissionReport& report, const QString& error) {
    finished_ = true;
    join();
    ui_->commissionRun->setEnabled(true);
    ui_->commissionStop->setEnabled(false);
    const bool ok = error.isEmpty() && report.succeeded();
    if (error.isEmpty()) {
        report_ = report;
        ui_->commissionLog->appendPlainText(summary(report));
    }
    const QString message =
        ok ? tr("Commissioned: every step ran. Write the files to use what was found.")
           : tr("Stopped: %1. No file written; the plate is level.")
                 .arg(error.isEmpty() ? QString::fromStdString(report.failure) : error);
    ui_->commissionStatus->setText(message);
    ui_->commissionStatus->setStyleSheet(ok ? QString() : "color: #b00000; font-weight: bold;");
    // A wiring finding that stopped the run can still be put right in the file.
    ui_->commissionWrite->setEnabled(ok || wiringFixOnly());
    ui_->commissionWrite->setText(ok || !wiringFixOnly() ? tr("&Write files…")
                                                         : tr("&Write the corrected rig file…"));
    emit finished(ok, message);
}

bool CommissionDialog::wiringFixOnly() const {
    return report_ && !report_->succeeded() && report_->servoCheck && report_->servoCheck->fixed;
}

QString CommissionDialog::writeFiles(const QString& rigPath, const QString& twinPath) {
    // Only a file that was there is kept: say which happened.
    auto kept = [&](bool backup) {
        return backup ? tr("the old one kept as %1.bak").arg(rigPath) : tr("a new file");
    };
    if (wiringFixOnly()) {
        bool backup = false;
        try {
            backup = config::saveRigConfig(rigPath.toStdString(), *report_->servoCheck->fixed);
        } catch (const std::exception& e) {
            return QString::fromUtf8(e.what());
        }
        return tr("Wrote the corrected channels and directions to %1 (%2); start the window with "
                  "it, connect, let it write the firmware's settings, and commission again.")
            .arg(rigPath, kept(backup));
    }
    if (!report_ || !report_->succeeded())
        return tr("nothing to write: no commissioning ran to the end");
    bool backup = false;
    try {
        backup = commission::writeCommissionFiles(*report_, rigPath.toStdString(),
                                                  twinPath.toStdString());
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    return tr("Wrote %1 (%2)%3; the window uses the new rig file from its next start.")
        .arg(rigPath, kept(backup), twinPath.isEmpty() ? QString() : tr(" and %1").arg(twinPath));
}

QString CommissionDialog::status() const {
    return ui_->commissionStatus->text();
}

void CommissionDialog::stop() {
    if (!busy())
        return;
    stopRequested_ = true;
    asked_.notify_all();
    ui_->commissionStatus->setText(tr("Stopping at the next frame; the plate goes level…"));
}

void CommissionDialog::reject() {
    if (busy()) {
        stop();  // closing asks a running commissioning to stop first
        return;
    }
    QDialog::reject();
}

}  // namespace ballplate::gui
