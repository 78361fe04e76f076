#include "control_panel.hpp"

#include <QFileDialog>
#include <QFileInfo>
#include <cmath>

#include "ballplate/common/event_log.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/pipeline/gains_file.hpp"
#include "ui_control_panel.h"
#include "user_files.hpp"

namespace ballplate::gui {
namespace {

constexpr double kPushMps = 0.15;

// The setting's own value while `box` still shows it as the box rounds it, else the box's: a
// loaded 33.3 ms prediction stays 33.3 ms when only Kp is edited.
double keptUnlessEdited(double settingValue, const QDoubleSpinBox& box, double boxPerSetting) {
    const double scale = std::pow(10.0, box.decimals());
    const double shown = std::round(settingValue * boxPerSetting * scale) / scale;
    return std::abs(box.value() - shown) < 0.5 / scale ? settingValue : box.value() / boxPerSetting;
}

const control::TrajectoryKind kKinds[] = {
    control::TrajectoryKind::Hold, control::TrajectoryKind::Circle,
    control::TrajectoryKind::FigureEight, control::TrajectoryKind::Square};

}  // namespace

ControlPanel::ControlPanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), host_(host), ui_(std::make_unique<Ui::ControlPanel>()) {
    ui_->setupUi(this);
    for (QDoubleSpinBox* spin : {ui_->kpX, ui_->kiX, ui_->kdX, ui_->kpY, ui_->kiY, ui_->kdY,
                                 ui_->predictionMs, ui_->moveTurn, ui_->turnLimit, ui_->moveShare})
        connect(spin, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
                [this] { pushGains(); });
    for (QDoubleSpinBox* spin : {ui_->setpointX, ui_->setpointY, ui_->pathRadius, ui_->pathPeriod})
        connect(spin, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
                [this] { pushTarget(); });
    connect(ui_->pathKind, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this] { pushTarget(); });
    connect(ui_->tiltLimit, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            [this](double deg) {
                if (!refreshing_)
                    host_.changeSettings(
                        [deg](pipeline::LoopSettings& s) { s.tiltLimitRad = degToRad(deg); });
            });
    connect(ui_->plainSteps, &QCheckBox::toggled, this, [this](bool plain) {
        if (!refreshing_)
            host_.changeSettings([plain](pipeline::LoopSettings& s) { s.plannedMoves = !plain; });
    });
    connect(ui_->learnLaps, &QCheckBox::toggled, this, [this](bool learn) {
        if (!refreshing_)
            host_.changeSettings([learn](pipeline::LoopSettings& s) { s.learnLaps = learn; });
    });
    connect(ui_->loadGains, &QPushButton::clicked, this, &ControlPanel::chooseGainsFile);
    // Folded away by default: the panel keeps its height on a laptop screen.
    ui_->timingBox->setVisible(false);
    connect(ui_->timingToggle, &QToolButton::toggled, ui_->timingBox, &QWidget::setVisible);
    connect(ui_->stepButton, &QPushButton::clicked, this, &ControlPanel::step);
    connect(ui_->pushButton, &QPushButton::clicked, this, &ControlPanel::pushBall);
    connect(ui_->dropButton, &QPushButton::clicked, this, &ControlPanel::dropBall);
    connect(&host_, &LoopHost::settingsEdited, this, &ControlPanel::refresh);
    connect(&host_, &LoopHost::snapshotReady, this, &ControlPanel::showSnapshot);
    refresh();
}

ControlPanel::~ControlPanel() = default;

void ControlPanel::pushGains() {
    if (refreshing_)
        return;
    const double filterS = host_.settings().gains.x.derivativeFilterS;
    const QString problem = host_.changeSettings([&](pipeline::LoopSettings& s) {
        s.gains.x = control::PidGains::fromOperatorUnits(ui_->kpX->value(), ui_->kiX->value(),
                                                         ui_->kdX->value(), filterS);
        s.gains.y = control::PidGains::fromOperatorUnits(ui_->kpY->value(), ui_->kiY->value(),
                                                         ui_->kdY->value(), filterS);
        s.gains.estimator.actuationDelayS =
            keptUnlessEdited(s.gains.estimator.actuationDelayS, *ui_->predictionMs, 1000.0);
        s.gains.moveTiltPerLoopDelayRad =
            keptUnlessEdited(s.gains.moveTiltPerLoopDelayRad, *ui_->moveTurn, radToDeg(1.0));
        s.gains.moveTiltShare = keptUnlessEdited(s.gains.moveTiltShare, *ui_->moveShare, 100.0);
        // The box's least value reads "none".
        if (ui_->turnLimit->value() <= ui_->turnLimit->minimum())
            s.gains.tiltRateLimitRadPerS.reset();
        else
            s.gains.tiltRateLimitRadPerS = keptUnlessEdited(
                s.gains.tiltRateLimitRadPerS.value_or(0.0), *ui_->turnLimit, radToDeg(1.0));
    });
    if (!problem.isEmpty())
        ui_->state->setText(tr("Gains not applied: %1").arg(problem));
}

void ControlPanel::chooseGainsFile() {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Load gains"), proposedUserFile("gains", QString()), tr("Gains (*.json)"));
    if (!path.isEmpty())
        loadGainsFrom(path);
}

bool ControlPanel::loadGainsFrom(const QString& path) {
    const QString name = QFileInfo(path).fileName();
    control::ControllerGains gains;
    std::string note;
    try {
        gains = pipeline::loadGainsFile(path.toStdString());
        note = pipeline::gainsFileNote(path.toStdString());
    } catch (const std::exception& e) {
        ui_->gainsSource->setText(tr("Not loaded: %1").arg(QString::fromStdString(e.what())));
        common::logEvent(common::LogLevel::Warning, "files",
                         std::string("gains file refused: ") + e.what());
        return false;
    }
    const QString problem =
        host_.changeSettings([&](pipeline::LoopSettings& s) { s.gains = gains; });
    if (!problem.isEmpty()) {
        ui_->gainsSource->setText(tr("Not applied: %1").arg(problem));
        return false;
    }
    ui_->gainsSource->setText(note.empty()
                                  ? tr("From %1").arg(name)
                                  : tr("From %1: %2").arg(name, QString::fromStdString(note)));
    common::logEvent(common::LogLevel::Info, "files", "gains loaded from " + path.toStdString());
    return true;
}

void ControlPanel::pushTarget() {
    if (refreshing_)
        return;
    const control::TrajectoryKind kind = kKinds[std::max(0, ui_->pathKind->currentIndex())];
    const double xM = cmToM(ui_->setpointX->value()), yM = cmToM(ui_->setpointY->value());
    const double radiusM = cmToM(ui_->pathRadius->value()), periodS = ui_->pathPeriod->value();
    const QString problem = host_.changeSettings([&](pipeline::LoopSettings& s) {
        s.target.point.xM = xM;
        s.target.point.yM = yM;
        s.target.drawnPath.clear();
        s.target.sequence.clear();
        s.target.trajectory.reset();
        if (kind != control::TrajectoryKind::Hold)
            s.target.trajectory = control::TrajectorySpec{kind, xM, yM, radiusM, periodS};
    });
    if (!problem.isEmpty())
        ui_->state->setText(tr("Path not applied: %1").arg(problem));
}

void ControlPanel::step() {
    const double nextXM = host_.settings().target.point.xM > 0.0 ? -0.05 : 0.05;
    host_.changeSettings([nextXM](pipeline::LoopSettings& s) {
        s.target = {};
        s.target.point.xM = nextXM;
    });
}

void ControlPanel::pushBall() {
    std::uniform_real_distribution<double> angle(0.0, 2.0 * kPi);
    const double a = angle(random_);
    host_.post([a](pipeline::ControlLoop& loop) {
        if (auto* twin = loop.twinFeed())
            twin->pushBall(kPushMps * std::cos(a), kPushMps * std::sin(a));
    });
    emit disturbed();
}

void ControlPanel::dropBall() {
    std::uniform_real_distribution<double> where(-0.07, 0.07);
    const double x = where(random_), y = where(random_);
    host_.post([x, y](pipeline::ControlLoop& loop) {
        if (auto* twin = loop.twinFeed())
            twin->placeBall(x, y);
    });
    emit disturbed();
}

void ControlPanel::refresh() {
    refreshing_ = true;
    const auto& s = host_.settings();
    ui_->tiltLimit->setValue(radToDeg(s.tiltLimitRad));
    ui_->kpX->setValue(s.gains.x.kpDegPerCm());
    ui_->kiX->setValue(s.gains.x.kiDegPerCmS());
    ui_->kdX->setValue(s.gains.x.kdDegSPerCm());
    ui_->kpY->setValue(s.gains.y.kpDegPerCm());
    ui_->kiY->setValue(s.gains.y.kiDegPerCmS());
    ui_->kdY->setValue(s.gains.y.kdDegSPerCm());
    ui_->predictionMs->setValue(1000.0 * s.gains.estimator.actuationDelayS);
    ui_->moveTurn->setValue(radToDeg(s.gains.moveTiltPerLoopDelayRad));
    ui_->moveShare->setValue(100.0 * s.gains.moveTiltShare);
    ui_->turnLimit->setValue(s.gains.tiltRateLimitRadPerS ? radToDeg(*s.gains.tiltRateLimitRadPerS)
                                                          : ui_->turnLimit->minimum());
    ui_->setpointX->setValue(mToCm(s.target.point.xM));
    ui_->setpointY->setValue(mToCm(s.target.point.yM));
    int kind = 0;
    if (s.target.trajectory) {
        for (int i = 0; i < 4; ++i) {
            if (kKinds[i] == s.target.trajectory->kind)
                kind = i;
        }
        ui_->pathRadius->setValue(mToCm(s.target.trajectory->radiusM));
        ui_->pathPeriod->setValue(s.target.trajectory->periodS);
    }
    ui_->pathKind->setCurrentIndex(kind);
    ui_->plainSteps->setChecked(!s.plannedMoves);
    ui_->learnLaps->setChecked(s.learnLaps);
    refreshing_ = false;
}

QString ControlPanel::withLapsLearnt(const QString& running, int lapsLearnt) {
    if (lapsLearnt < 0)
        return running;
    if (lapsLearnt == 0)
        return tr("%1, learning from the next lap").arg(running);
    return lapsLearnt == 1 ? tr("%1, learnt from 1 lap").arg(running)
                           : tr("%1, learnt from %2 laps").arg(running).arg(lapsLearnt);
}

QString ControlPanel::runningText(const pipeline::LoopSnapshot& s) {
    if (safety::isLatched(s.arming))
        return tr("Stopped: nothing runs until the stop is cleared");
    if (s.stopped)
        return tr("Held level: choose Manual or Balance to move the plate");
    if (s.mode != pipeline::LoopMode::Balance)
        return s.mode == pipeline::LoopMode::Manual ? tr("Not balancing: manual tilt")
                                                    : tr("Not balancing: the plate is held level");
    switch (s.targetKind) {
        case pipeline::TargetKind::Sequence:
            if (s.sequenceFinished)
                return s.sequenceSucceeded ? tr("Sequence done: %1 targets in %2 s")
                                                 .arg(s.sequenceTargets)
                                                 .arg(s.sequenceElapsedS, 0, 'f', 1)
                                           : tr("Sequence ended with a target given up, after %1 s")
                                                 .arg(s.sequenceElapsedS, 0, 'f', 1);
            return tr("Running a sequence: target %1 of %2, %3 s on it")
                .arg(s.sequenceIndex + 1)
                .arg(s.sequenceTargets)
                .arg(s.sequenceTargetS, 0, 'f', 1);
        case pipeline::TargetKind::Path: {
            const control::TrajectorySpec& path = *s.path;
            const QString kind = path.kind == control::TrajectoryKind::Circle ? tr("circle")
                                 : path.kind == control::TrajectoryKind::FigureEight
                                     ? tr("figure-eight")
                                     : tr("square");
            const QString running = tr("Running a %1, %2 cm, %3 s a lap: lap %4")
                                        .arg(kind)
                                        .arg(mToCm(path.radiusM), 0, 'f', 1)
                                        .arg(path.periodS, 0, 'f', 1)
                                        .arg(static_cast<int>(s.targetElapsedS / path.periodS) + 1);
            return withLapsLearnt(running, s.lapsLearnt);
        }
        case pipeline::TargetKind::DrawnPath:
            return withLapsLearnt(tr("Running the drawn path (%1 points) at %2 cm/s, for %3 s")
                                      .arg(s.drawnPathPoints)
                                      .arg(mToCm(s.drawnPathSpeedMps), 0, 'f', 1)
                                      .arg(s.targetElapsedS, 0, 'f', 0),
                                  s.lapsLearnt);
        case pipeline::TargetKind::Point:
            break;
    }
    const QString point = tr("Holding (%1, %2) cm")
                              .arg(mToCm(s.setpoint.xM), 0, 'f', 1)
                              .arg(mToCm(s.setpoint.yM), 0, 'f', 1);
    return s.setpointSource.empty()
               ? point
               : tr("%1, from %2").arg(point, QString::fromStdString(s.setpointSource));
}

void ControlPanel::showSnapshot(const SnapshotPtr& s) {
    if (visibleRegion().isEmpty())
        return;  // hidden, or a tab behind another
    ui_->running->setText(runningText(*s));
    // With a real rig attached the twin only runs beside it, held level: its ball is not
    // the operator's to play with then.
    const bool realRig = s->rigKind == rig::RigKind::Serial;
    ui_->twinGroup->setEnabled(s->feedKind == pipeline::FeedKind::Twin && !realRig);
    ui_->twinGroup->setToolTip(realRig ? tr("A serial rig is attached: the twin runs beside it, "
                                            "held level, and its ball is not driven")
                                       : QString());
    if (s->moveDurationS > 0.0) {
        ui_->moveLabel->setText(s->moveLeftS > 0.0
                                    ? tr("Move of %1 s, %2 s to go")
                                          .arg(s->moveDurationS, 0, 'f', 2)
                                          .arg(s->moveLeftS, 0, 'f', 2)
                                    : tr("Last move took %1 s").arg(s->moveDurationS, 0, 'f', 2));
    } else {
        ui_->moveLabel->setText(host_.settings().plannedMoves ? tr("No move planned")
                                                              : tr("Setpoints jump"));
    }
    if (!s->ballFound) {
        ui_->state->setText(tr("No ball: %1").arg(QString::fromStdString(s->ballProblem)));
        return;
    }
    const double errorMm =
        1000.0 * std::hypot(s->ballXM - s->setpoint.xM, s->ballYM - s->setpoint.yM);
    ui_->state->setText(tr("Ball at (%1, %2) cm, %3 mm from the setpoint%4")
                            .arg(mToCm(s->ballXM), 0, 'f', 1)
                            .arg(mToCm(s->ballYM), 0, 'f', 1)
                            .arg(errorMm, 0, 'f', 1)
                            .arg(s->commandSaturated ? tr(", tilt at its limit") : QString()));
}

}  // namespace ballplate::gui
