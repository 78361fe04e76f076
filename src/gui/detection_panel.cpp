#include "detection_panel.hpp"

#include <QMessageBox>

#include "ballplate/pipeline/profile.hpp"
#include "image_convert.hpp"
#include "live_stop_dialogs.hpp"
#include "ui_detection_panel.h"
#include "user_files.hpp"

namespace ballplate::gui {
namespace {

constexpr qint64 kPickedShownMs = 4000;

}  // namespace

DetectionPanel::DetectionPanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), host_(host), ui_(std::make_unique<Ui::DetectionPanel>()) {
    ui_->setupUi(this);
    ui_->mask->setMinimumSize(120, 80);  // below the sliders, in what height is left
    pair(ui_->hueMinSlider, ui_->hueMin);
    pair(ui_->hueMaxSlider, ui_->hueMax);
    pair(ui_->satMinSlider, ui_->satMin);
    pair(ui_->satMaxSlider, ui_->satMax);
    pair(ui_->valMinSlider, ui_->valMin);
    pair(ui_->valMaxSlider, ui_->valMax);
    for (QSpinBox* spin : {ui_->erode, ui_->dilate})
        connect(spin, qOverload<int>(&QSpinBox::valueChanged), this, [this] { push(); });
    for (QDoubleSpinBox* spin : {ui_->minRadius, ui_->maxRadius})
        connect(spin, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this] { push(); });
    connect(ui_->saveSettings, &QPushButton::clicked, this, [this] {
        const QString file =
            chooseFileToSave(this, tr("Save ball detection"),
                             proposedUserFile("profiles", "ball.json"), tr("JSON (*.json)"));
        if (file.isEmpty())
            return;
        try {
            pipeline::saveBallSettings(file.toStdString(), host_.settings().ball);
        } catch (const std::exception& e) {
            showWarning(this, tr("Not saved"), QString::fromUtf8(e.what()));
        }
    });
    connect(ui_->loadSettings, &QPushButton::clicked, this, [this] {
        const QString file =
            chooseFileToOpen(this, tr("Load ball detection"), {}, tr("JSON (*.json)"));
        if (file.isEmpty())
            return;
        try {
            const auto ball = pipeline::loadBallSettings(file.toStdString());
            host_.changeSettings([&](pipeline::LoopSettings& s) { s.ball = ball; });
            refresh();
        } catch (const std::exception& e) {
            showWarning(this, tr("Not loaded"), QString::fromUtf8(e.what()));
        }
    });
    connect(ui_->pickColour, &QPushButton::toggled, this, [this](bool picking) {
        ui_->state->setText(picking ? tr("Now click the ball in the camera view") : QString());
        picked_ = false;
    });
    connect(&host_, &LoopHost::snapshotReady, this, &DetectionPanel::showSnapshot);
    connect(&host_, &LoopHost::settingsReplaced, this, &DetectionPanel::refresh);
    refresh();
}

DetectionPanel::~DetectionPanel() = default;

void DetectionPanel::pair(QSlider* slider, QSpinBox* spin) {
    connect(slider, &QSlider::valueChanged, spin, &QSpinBox::setValue);
    connect(spin, qOverload<int>(&QSpinBox::valueChanged), slider, &QSlider::setValue);
    connect(spin, qOverload<int>(&QSpinBox::valueChanged), this, [this] { push(); });
}

void DetectionPanel::refresh() {
    refreshing_ = true;
    const auto& b = host_.settings().ball;
    ui_->hueMin->setValue(b.hsv.hueMin);
    ui_->hueMax->setValue(b.hsv.hueMax);
    ui_->satMin->setValue(b.hsv.satMin);
    ui_->satMax->setValue(b.hsv.satMax);
    ui_->valMin->setValue(b.hsv.valMin);
    ui_->valMax->setValue(b.hsv.valMax);
    ui_->erode->setValue(b.erodeIterations);
    ui_->dilate->setValue(b.dilateIterations);
    ui_->minRadius->setValue(b.minRadiusPx);
    ui_->maxRadius->setValue(b.maxRadiusPx);
    refreshing_ = false;
}

void DetectionPanel::push() {
    if (refreshing_)
        return;
    picked_ = false;  // the window picked is no longer the one in force
    const QString problem = host_.changeSettings([this](pipeline::LoopSettings& s) {
        s.ball.hsv = {ui_->hueMin->value(), ui_->hueMax->value(), ui_->satMin->value(),
                      ui_->satMax->value(), ui_->valMin->value(), ui_->valMax->value()};
        s.ball.erodeIterations = ui_->erode->value();
        s.ball.dilateIterations = ui_->dilate->value();
        s.ball.minRadiusPx = ui_->minRadius->value();
        s.ball.maxRadiusPx = ui_->maxRadius->value();
    });
    if (!problem.isEmpty())
        ui_->state->setText(tr("Not applied: %1").arg(problem));
}

void DetectionPanel::pickColour(QPointF imagePx, const SnapshotPtr& shown) {
    if (!ui_->pickColour->isChecked() || !shown)
        return;
    ui_->pickColour->setChecked(false);
    const auto range = vision::hsvRangeAround(
        shown->frame, cv::Point(qRound(imagePx.x()), qRound(imagePx.y())), 4);
    if (!range) {
        ui_->state->setText(tr("That spot has no colour to pick; click the ball."));
        return;
    }
    host_.changeSettings([&](pipeline::LoopSettings& s) { s.ball.hsv = *range; });
    refresh();
    picked_ = true;
    pickedAt_.start();
    ui_->state->setText(tr("Picked H %1–%2, S ≥ %3, V ≥ %4")
                            .arg(range->hueMin)
                            .arg(range->hueMax)
                            .arg(range->satMin)
                            .arg(range->valMin));
}

void DetectionPanel::setMaskWanted(bool wanted) {
    if (host_.settings().wantMask != wanted)
        host_.changeSettings([wanted](pipeline::LoopSettings& s) { s.wantMask = wanted; });
}

bool DetectionPanel::onlyPartOfTheBall(const pipeline::LoopSnapshot& s) {
    // A whole ball's mask fills nearly its outline even with its shadow side dim; a mask that
    // keeps only the highlight or one side is a fraction of it.
    return s.ballFound && s.overlay.ballExpectedRadiusPx > 0.0f &&
           s.overlay.ballRadiusPx < kPartOfTheBall * s.overlay.ballExpectedRadiusPx;
}

QString DetectionPanel::ballStateText(const pipeline::LoopSnapshot& s) {
    if (!s.ballFound)
        return tr("no ball: %1").arg(QString::fromStdString(s.ballProblem));
    if (onlyPartOfTheBall(s))
        return tr("⚠ only part of the ball is in the mask: r = %1 px where the whole ball is %2 px "
                  "(lower S min or V min, or pick again)")
            .arg(s.overlay.ballRadiusPx, 0, 'f', 1)
            .arg(s.overlay.ballExpectedRadiusPx, 0, 'f', 1);
    return tr("ball found, r = %1 px (the whole ball: %2 px)")
        .arg(s.overlay.ballRadiusPx, 0, 'f', 1)
        .arg(s.overlay.ballExpectedRadiusPx, 0, 'f', 1);
}

void DetectionPanel::showSnapshot(const SnapshotPtr& s) {
    if (visibleRegion().isEmpty())
        return;  // hidden, or a tab behind another
    if (!s->mask.empty())
        ui_->mask->setImage(toQImage(s->mask, ui_->mask->size() * devicePixelRatioF()),
                            QSize(s->mask.cols, s->mask.rows));
    // What was picked stays in sight a few seconds, then the detection's own state.
    if (picked_ && pickedAt_.elapsed() > kPickedShownMs)
        picked_ = false;
    if (ui_->pickColour->isChecked() || picked_)
        return;
    if (!s->settingsProblem.empty()) {
        ui_->state->setText(
            tr("Loop kept its last settings: %1").arg(QString::fromStdString(s->settingsProblem)));
        return;
    }
    ui_->state->setText(ballStateText(*s));
}

}  // namespace ballplate::gui
