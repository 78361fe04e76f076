#include "plots_panel.hpp"

#include <QtCharts/QChart>
#include <QtCharts/QLineSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>
#include <cmath>
#include <utility>

#include "ballplate/common/units.hpp"
#include "ui_plots_panel.h"

using namespace QtCharts;

namespace ballplate::gui {
namespace {

constexpr double kSettledM = 0.005;  // as `ballplate sim`: within 5 mm
constexpr double kStepM = 0.01;      // a setpoint jump larger than this is a step

QChart* makeChart(const QString& title, const QStringList& names, QLineSeries** series,
                  QValueAxis** timeAxis, QValueAxis** valueAxis, const QString& unit) {
    auto* chart = new QChart();
    chart->setTitle(title);
    chart->legend()->setAlignment(Qt::AlignRight);
    chart->setMargins(QMargins(2, 2, 2, 2));
    QFont small;
    small.setPointSize(7);
    *timeAxis = new QValueAxis();
    (*timeAxis)->setLabelFormat("%.0f");
    (*timeAxis)->setTickCount(6);
    *valueAxis = new QValueAxis();
    (*valueAxis)->setTitleText(unit);
    (*valueAxis)->setLabelFormat("%.1f");  // a ±1° range would read "1, 1, 0, −1, −1"
    (*valueAxis)->setTickCount(5);
    for (QValueAxis* axis : {*timeAxis, *valueAxis}) {
        axis->setLabelsFont(small);
        axis->setTitleFont(small);
    }
    chart->legend()->setFont(small);
    QFont titleFont;
    titleFont.setPointSize(8);
    chart->setTitleFont(titleFont);
    chart->addAxis(*timeAxis, Qt::AlignBottom);
    chart->addAxis(*valueAxis, Qt::AlignLeft);
    for (int i = 0; i < names.size(); ++i) {
        series[i] = new QLineSeries();
        series[i]->setName(names[i]);
        series[i]->setUseOpenGL(false);
        chart->addSeries(series[i]);
        series[i]->attachAxis(*timeAxis);
        series[i]->attachAxis(*valueAxis);
    }
    return chart;
}

}  // namespace

PlotsPanel::PlotsPanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), ui_(std::make_unique<Ui::PlotsPanel>()) {
    ui_->setupUi(this);
    ui_->positionChart->setChart(makeChart(tr("Ball and setpoint"),
                                           {"x", "y", tr("set x"), tr("set y")}, position_.data(),
                                           &timeAxes_[0], &valueAxes_[0], "cm"));
    ui_->tiltChart->setChart(makeChart(tr("Tilt command"), {"α", "β"}, tilt_.data(), &timeAxes_[1],
                                       &valueAxes_[1], "°"));
    ui_->timingChart->setChart(makeChart(tr("Loop timing"), {tr("plate"), tr("ball"), tr("tick")},
                                         timing_.data(), &timeAxes_[2], &valueAxes_[2], "ms"));
    position_[2]->setPen(QPen(position_[0]->pen().color(), 1, Qt::DashLine));
    position_[3]->setPen(QPen(position_[1]->pen().color(), 1, Qt::DashLine));
    for (QtCharts::QChartView* view : {ui_->positionChart, ui_->tiltChart, ui_->timingChart}) {
        view->setRenderHint(QPainter::Antialiasing, false);
        view->setMinimumSize(260, 170);
    }
    connect(&host, &LoopHost::snapshotReady, this, &PlotsPanel::add);
}

PlotsPanel::~PlotsPanel() = default;

void PlotsPanel::add(const SnapshotPtr& s) {
    if (!samples_.empty() && s->timeS < samples_.back().t) {
        samples_.clear();  // a new source restarted the clock: nothing before it counts
        lastStepS_.reset();
        stats_.settlingS.reset();
        lastOutsideS_ = s->timeS;
    }
    samples_.push_back({s->timeS, mToCm(s->ballXM), mToCm(s->ballYM), mToCm(s->setpoint.xM),
                        mToCm(s->setpoint.yM), radToDeg(s->commandTilt.alphaRad),
                        radToDeg(s->commandTilt.betaRad), 1000 * s->timings.plateS,
                        1000 * s->timings.ballS, 1000 * s->timings.totalS, s->ballFound});
    const double keepS = 120.0;  // the longest window
    while (!samples_.empty() && samples_.front().t < s->timeS - keepS)
        samples_.pop_front();
    updateStats(*s);
    if (!ui_->pause->isChecked() && !visibleRegion().isEmpty())
        redraw();
}

void PlotsPanel::updateStats(const pipeline::LoopSnapshot& s) {
    const double windowS = ui_->window->value();
    double sum = 0.0;
    int n = 0;
    for (const Sample& x : samples_) {
        if (x.t < s.timeS - windowS || !x.ballFound)
            continue;
        const double e = std::hypot(x.ballX - x.setX, x.ballY - x.setY) * 10.0;  // mm
        sum += e * e;
        ++n;
    }
    stats_.rmsErrorMm.reset();
    if (n > 0)
        stats_.rmsErrorMm = std::sqrt(sum / n);
    const double setpointMovedM = std::hypot(s.setpoint.xM - lastSetX_, s.setpoint.yM - lastSetY_);
    if (setpointMovedM > kStepM || std::exchange(restartSettling_, false)) {
        lastStepS_ = s.timeS;
        lastOutsideS_ = s.timeS;
        stats_.settlingS.reset();
    }
    // A path, drawn path or stream moves the setpoint on every tick: nothing settles, and the
    // last "step" would otherwise be timed for as long as the path runs.
    movingTarget_ = s.setpoint.vxMps != 0.0 || s.setpoint.vyMps != 0.0 ||
                    (setpointMovedM > 0.0 && setpointMovedM <= kStepM);
    if (movingTarget_) {
        lastStepS_.reset();
        stats_.settlingS.reset();
    }
    lastSetX_ = s.setpoint.xM;
    lastSetY_ = s.setpoint.yM;
    const double error = std::hypot(s.ballXM - s.setpoint.xM, s.ballYM - s.setpoint.yM);
    if (!s.ballFound || error > kSettledM)
        lastOutsideS_ = s.timeS;
    // Settled once the ball has stayed in the band for half a second; the figure then stands
    // until the next step, whatever the ball does later.
    if (lastStepS_ && !stats_.settlingS && s.timeS - lastOutsideS_ > 0.5)
        stats_.settlingS = lastOutsideS_ - *lastStepS_;
    stats_.fps = s.fps;
    stats_.plateMs = 1000 * s.timings.plateS;
    stats_.ballMs = 1000 * s.timings.ballS;
    stats_.controlMs = 1000 * (s.timings.controlS + s.timings.sendS);
    stats_.endToEndMs = 1000 * s.timings.endToEndS;
    const QString rms =
        stats_.rmsErrorMm ? tr("%1 mm").arg(*stats_.rmsErrorMm, 0, 'f', 2) : tr("– (no ball)");
    QString settling = movingTarget_      ? tr("– (a moving target)")
                       : !lastStepS_      ? tr("no step yet")
                       : stats_.settlingS ? tr("%1 s").arg(*stats_.settlingS, 0, 'f', 2)
                                          : tr("settling…");
    ui_->stats->setText(tr("RMS error  %1\nsettling   %2\nrate       %3 fps\nplate      %4 ms\n"
                           "ball       %5 ms\ncontrol    %6 ms\nend to end %7 ms")
                            .arg(rms)
                            .arg(settling)
                            .arg(stats_.fps, 0, 'f', 1)
                            .arg(stats_.plateMs, 0, 'f', 2)
                            .arg(stats_.ballMs, 0, 'f', 2)
                            .arg(stats_.controlMs, 0, 'f', 2)
                            .arg(stats_.endToEndMs, 0, 'f', 1));
}

void PlotsPanel::redraw() {
    if (samples_.empty())
        return;
    const double endS = samples_.back().t;
    const double startS = endS - ui_->window->value();
    QVector<QPointF> position[4], tilt[2], timing[3];
    double tiltMax = 1.0, timingMax = 1.0;
    for (const Sample& x : samples_) {
        if (x.t < startS)
            continue;
        if (x.ballFound) {
            position[0].append({x.t, x.ballX});
            position[1].append({x.t, x.ballY});
        }
        position[2].append({x.t, x.setX});
        position[3].append({x.t, x.setY});
        tilt[0].append({x.t, x.alpha});
        tilt[1].append({x.t, x.beta});
        timing[0].append({x.t, x.plateMs});
        timing[1].append({x.t, x.ballMs});
        timing[2].append({x.t, x.totalMs});
        tiltMax = std::max({tiltMax, std::abs(x.alpha), std::abs(x.beta)});
        timingMax = std::max(timingMax, x.totalMs);
    }
    for (int i = 0; i < 4; ++i)
        position_[i]->replace(position[i]);
    for (int i = 0; i < 2; ++i)
        tilt_[i]->replace(tilt[i]);
    for (int i = 0; i < 3; ++i)
        timing_[i]->replace(timing[i]);
    for (QValueAxis* axis : timeAxes_)
        axis->setRange(startS, endS);
    valueAxes_[0]->setRange(-15, 15);
    valueAxes_[1]->setRange(-std::ceil(tiltMax), std::ceil(tiltMax));
    valueAxes_[2]->setRange(0, std::ceil(timingMax * 1.2));
}

}  // namespace ballplate::gui
