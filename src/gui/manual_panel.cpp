#include "manual_panel.hpp"

#include <QKeyEvent>
#include <cmath>

#include "ballplate/common/units.hpp"
#include "ui_manual_panel.h"

namespace ballplate::gui {
namespace {

// Frames averaged into a level taken from the window: one second of a 30 fps camera.
constexpr int kLevelFrames = 30;

}  // namespace

ManualPanel::ManualPanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), host_(host), ui_(std::make_unique<Ui::ManualPanel>()) {
    ui_->setupUi(this);
    // Sliders count tenths of a degree.
    connect(ui_->alphaSlider, &QSlider::valueChanged, this, [this](int tenths) {
        if (!refreshing_)
            requestTilt(tenths / 10.0, ui_->beta->value());
    });
    connect(ui_->betaSlider, &QSlider::valueChanged, this, [this](int tenths) {
        if (!refreshing_)
            requestTilt(ui_->alpha->value(), tenths / 10.0);
    });
    connect(ui_->alpha, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double deg) {
        if (!refreshing_)
            requestTilt(deg, ui_->beta->value());
    });
    connect(ui_->beta, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this](double deg) {
        if (!refreshing_)
            requestTilt(ui_->alpha->value(), deg);
    });
    connect(ui_->captureLevel, &QPushButton::clicked, this, [this] {
        host_.post([](pipeline::ControlLoop& loop) { loop.captureLevelReference(kLevelFrames); });
    });
    for (QDoubleSpinBox* trim : {ui_->trim1, ui_->trim2, ui_->trim3})
        connect(trim, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
                [this] { pushTrims(); });
    connect(&host_, &LoopHost::snapshotReady, this, &ManualPanel::showSnapshot);
    connect(&host_, &LoopHost::settingsEdited, this, &ManualPanel::refresh);
    refresh();
}

ManualPanel::~ManualPanel() = default;

bool ManualPanel::requestTilt(double alphaDeg, double betaDeg) {
    if (const QString why = jogRefusal(host_.latest()); !why.isEmpty()) {
        ui_->state->setText(tr("Refused: %1").arg(why));
        refresh();  // put the sliders back where the loop is
        return false;
    }
    // A jog is the operator's choice of Manual: a plate held level since a connect takes it.
    const QString problem =
        host_.chooseMode(pipeline::LoopMode::Manual, {degToRad(alphaDeg), degToRad(betaDeg)});
    if (!problem.isEmpty()) {
        ui_->state->setText(problem);
        return false;
    }
    return true;
}

void ManualPanel::level() {
    host_.chooseMode(pipeline::LoopMode::Level);
}

QString ManualPanel::jogRefusal(const SnapshotPtr& s) const {
    if (s && (safety::isLatched(s->arming) || s->link.alarm != 0))
        return tr("a stop is latched; Clear it, then jog");
    // Before the loop's first tick, it will run the settings' mode.
    const pipeline::LoopMode running = s ? s->mode : host_.settings().mode;
    if (running == pipeline::LoopMode::Balance)
        return tr("the controller is balancing; choose Manual above to jog by hand");
    return {};
}

void ManualPanel::pushTrims() {
    if (refreshing_)
        return;
    host_.changeSettings([this](pipeline::LoopSettings& s) {
        s.trimUs = {ui_->trim1->value(), ui_->trim2->value(), ui_->trim3->value()};
    });
}

void ManualPanel::keyPressEvent(QKeyEvent* event) {
    const double step = ui_->jogStep->value();
    double alpha = ui_->alpha->value(), beta = ui_->beta->value();
    switch (event->key()) {
        case Qt::Key_Up:
            alpha += step;
            break;
        case Qt::Key_Down:
            alpha -= step;
            break;
        case Qt::Key_Right:
            beta += step;
            break;
        case Qt::Key_Left:
            beta -= step;
            break;
        case Qt::Key_Home:
            level();
            return;
        default:
            QWidget::keyPressEvent(event);
            return;
    }
    const double limit = radToDeg(host_.settings().tiltLimitRad);
    requestTilt(std::clamp(alpha, -limit, limit), std::clamp(beta, -limit, limit));
}

void ManualPanel::refresh() {
    refreshing_ = true;
    const auto& s = host_.settings();
    const double limit = radToDeg(s.tiltLimitRad);
    for (QDoubleSpinBox* spin : {ui_->alpha, ui_->beta})
        spin->setRange(-limit, limit);
    for (QSlider* slider : {ui_->alphaSlider, ui_->betaSlider})
        slider->setRange(-qRound(limit * 10), qRound(limit * 10));
    const double alpha = s.mode == pipeline::LoopMode::Manual ? radToDeg(s.manualTilt.alphaRad) : 0;
    const double beta = s.mode == pipeline::LoopMode::Manual ? radToDeg(s.manualTilt.betaRad) : 0;
    ui_->alpha->setValue(alpha);
    ui_->beta->setValue(beta);
    ui_->alphaSlider->setValue(qRound(alpha * 10));
    ui_->betaSlider->setValue(qRound(beta * 10));
    ui_->trim1->setValue(s.trimUs[0]);
    ui_->trim2->setValue(s.trimUs[1]);
    ui_->trim3->setValue(s.trimUs[2]);
    refreshing_ = false;
}

void ManualPanel::showSnapshot(const SnapshotPtr& s) {
    // The jog controls follow what the loop runs, not the settings: a plate held level since a
    // connect may be jogged whatever mode the settings last had.
    const bool mayJog = jogRefusal(s).isEmpty();
    for (QWidget* w : std::initializer_list<QWidget*>{ui_->alpha, ui_->beta, ui_->alphaSlider,
                                                      ui_->betaSlider, ui_->jogStep})
        w->setEnabled(mayJog);
    if (mayJog && ui_->state->text().startsWith(tr("Refused")))
        ui_->state->clear();
    if (visibleRegion().isEmpty())
        return;  // hidden, or a tab behind another
    QLabel* angles[] = {ui_->angle1, ui_->angle2, ui_->angle3};
    QLabel* pulses[] = {ui_->pulse1, ui_->pulse2, ui_->pulse3};
    for (int i = 0; i < 3; ++i) {
        angles[i]->setText(QString::fromUtf8("%1°").arg(s->servoDeg[i], 0, 'f', 2));
        pulses[i]->setText(QString::fromUtf8("%1 µs").arg(s->pulsesUs[i], 0, 'f', 1));
    }
    ui_->measured->setText(s->measuredTiltValid
                               ? QString::fromUtf8("%1°, %2°")
                                     .arg(radToDeg(s->measuredTilt.alphaRad), 0, 'f', 2)
                                     .arg(radToDeg(s->measuredTilt.betaRad), 0, 'f', 2)
                               : tr("no level reference or no plate"));
    if (s->levelCaptureFrames > 0) {
        ui_->levelState->setText(
            tr("Taking the level: %1 of %2 frames…").arg(s->levelCaptureFrames).arg(kLevelFrames));
    } else if (!s->levelCaptureProblem.empty()) {
        ui_->levelState->setText(QString::fromStdString(s->levelCaptureProblem));
    } else if (s->levelReference && s->levelReference->frames > 1) {
        QString text = QString::fromUtf8("Level from %1 frames, spread %2°")
                           .arg(s->levelReference->frames)
                           .arg(s->levelReference->spreadDeg, 0, 'f', 3);
        if (s->cornerNoisePx)
            text += tr("; corners fit %1 px, so a pose may fit within %2 px")
                        .arg(*s->cornerNoisePx, 0, 'f', 2)
                        .arg(s->poseFitLimitPx, 0, 'f', 2);
        ui_->levelState->setText(text);
    }
    if (!ui_->state->text().startsWith(tr("Refused"))) {
        QString text = !mayJog ? tr("Not now: %1.").arg(jogRefusal(s))
                               : tr("Command %1°, %2°")
                                     .arg(radToDeg(s->commandTilt.alphaRad), 0, 'f', 1)
                                     .arg(radToDeg(s->commandTilt.betaRad), 0, 'f', 1);
        if (s->commandSaturated && s->mode == pipeline::LoopMode::Manual)
            text += tr(" (limited: beyond the reachable tilt)");
        if (!s->commandProblem.empty())
            text += tr(" — not sent: %1").arg(QString::fromStdString(s->commandProblem));
        ui_->state->setText(text);
    }
}

}  // namespace ballplate::gui
