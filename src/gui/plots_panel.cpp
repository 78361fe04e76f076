#include "plots_panel.hpp"

#include <QGraphicsSimpleTextItem>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>
#include <cmath>
#include <utility>

#include "ballplate/common/units.hpp"
#include "plot_navigator.hpp"
#include "ui_plots_panel.h"

using namespace QtCharts;

namespace ballplate::gui {
namespace {

constexpr double kSettledM = 0.005;  // as `ballplate sim`: within 5 mm
constexpr double kStepM = 0.01;      // a setpoint jump larger than this is a step
constexpr double kKeepS = 120.0;     // the longest window, and what zooming out can reach
// The narrowest autoscaled span: 2 mm, 0.2°, 0.5 ms, so the hold's noise shows as noise.
constexpr double kLeastSpan[] = {0.2, 0.2, 0.5};
constexpr double kLeastTimeSpanS = 0.2;

// Colours told apart at a glance: the ball's axes blue and orange, their setpoints red and
// purple (dashed); the tilt's α and β as the ball's; the timings green, brown and grey.
const QColor kBallX(31, 119, 180), kBallY(255, 127, 14), kSetX(214, 39, 40), kSetY(148, 103, 189);
const QColor kPlate(44, 160, 44), kBallStage(140, 86, 75), kTick(127, 127, 127);

QChart* makeChart(const QString& title, const QStringList& names, QLineSeries** series,
                  QValueAxis** timeAxis, QValueAxis** valueAxis, const QString& unit) {
    auto* chart = new QChart();
    // No title line: it would take the height a plot has least of in a laptop's window. The
    // legend names the lines; the tooltip names the plot.
    chart->setToolTip(title);
    chart->legend()->setAlignment(Qt::AlignTop);  // one line, leaving the height to the plot
    chart->setMargins(QMargins(2, 2, 2, 2));
    QFont small;
    small.setPointSize(7);
    *timeAxis = new QValueAxis();
    (*timeAxis)->setLabelFormat("%.1f");
    (*timeAxis)->setTickCount(6);
    (*timeAxis)->setTitleText(QObject::tr("time (s)"));
    *valueAxis = new QValueAxis();
    (*valueAxis)->setTitleText(unit);
    (*valueAxis)->setLabelFormat("%.2f");  // a ±1° range would read "1, 1, 0, −1, −1"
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
    ui_->positionChart->setChart(makeChart(tr("ball, setpoint"),
                                           {"x", "y", tr("set x"), tr("set y")}, position_.data(),
                                           &timeAxes_[0], &valueAxes_[0], "cm"));
    ui_->tiltChart->setChart(makeChart(tr("tilt command"), {"α", "β"}, tilt_.data(), &timeAxes_[1],
                                       &valueAxes_[1], "°"));
    ui_->timingChart->setChart(makeChart(tr("loop timing"), {tr("plate"), tr("ball"), tr("tick")},
                                         timing_.data(), &timeAxes_[2], &valueAxes_[2], "ms"));
    position_[0]->setPen(QPen(kBallX, 2));
    position_[1]->setPen(QPen(kBallY, 2));
    position_[2]->setPen(QPen(kSetX, 1.5, Qt::DashLine));
    position_[3]->setPen(QPen(kSetY, 1.5, Qt::DashLine));
    tilt_[0]->setPen(QPen(kBallX, 1.5));
    tilt_[1]->setPen(QPen(kBallY, 1.5));
    timing_[0]->setPen(QPen(kPlate, 1.5));
    timing_[1]->setPen(QPen(kBallStage, 1.5));
    timing_[2]->setPen(QPen(kTick, 1.5));
    const std::vector<QtCharts::QChartView*> views = {ui_->positionChart, ui_->tiltChart,
                                                      ui_->timingChart};
    QFont small;
    small.setPointSize(7);
    for (int i = 0; i < 3; ++i) {
        views[i]->setRenderHint(QPainter::Antialiasing, false);
        views[i]->setMinimumSize(200, 100);
        charts_[i] = views[i]->chart();
        readouts_[i] = new QGraphicsSimpleTextItem(charts_[i]);
        readouts_[i]->setFont(small);
        readouts_[i]->setZValue(10);
    }
    auto* navigator = new PlotNavigator(views, this);
    connect(navigator, &PlotNavigator::zoomTime, this, &PlotsPanel::zoomTime);
    connect(navigator, &PlotNavigator::zoomValues, this,
            [this](int plot, double factor, double at) {
                zoomValues(static_cast<Plot>(plot), factor, at);
            });
    connect(navigator, &PlotNavigator::pan, this, [this](int plot, double byS, double byValue) {
        pan(static_cast<Plot>(plot), byS, byValue);
    });
    connect(navigator, &PlotNavigator::hovered, this, [this](int plot, double atS) {
        if (plot < 0) {
            for (auto* readout : readouts_)
                readout->setText(QString());
            return;
        }
        showReadout(static_cast<Plot>(plot), atS);
    });
    connect(navigator, &PlotNavigator::followAgain, this, &PlotsPanel::follow);
    connect(ui_->follow, &QPushButton::clicked, this, &PlotsPanel::follow);
    connect(ui_->pause, &QCheckBox::toggled, this, [this](bool paused) {
        if (paused) {
            const auto [startS, endS] = timeRange();  // hold what is on show
            viewStartS_ = startS;
            viewEndS_ = endS;
            following_ = false;
        } else {
            following_ = true;
        }
        redraw();
    });
    connect(ui_->autoscale, &QCheckBox::toggled, this, [this](bool on) {
        if (!on)
            for (int i = 0; i < 3; ++i)
                manualRanges_[i] = {valueAxes_[i]->min(), valueAxes_[i]->max()};
        redraw();
    });
    connect(ui_->window, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            [this] { redraw(); });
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
    while (!samples_.empty() && samples_.front().t < s->timeS - kKeepS)
        samples_.pop_front();
    updateStats(*s);
    // Zoomed, panned or paused, the plots hold still: new data shows once they follow again.
    if (following_ && !visibleRegion().isEmpty())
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
    ui_->stats->setText(tr("RMS error %1 · settling %2 · %3 fps\n"
                           "plate %4 · ball %5 · control %6 · end to end %7 ms")
                            .arg(rms)
                            .arg(settling)
                            .arg(stats_.fps, 0, 'f', 1)
                            .arg(stats_.plateMs, 0, 'f', 2)
                            .arg(stats_.ballMs, 0, 'f', 2)
                            .arg(stats_.controlMs, 0, 'f', 2)
                            .arg(stats_.endToEndMs, 0, 'f', 1));
}

std::pair<double, double> PlotsPanel::timeRange() const {
    if (!following_)
        return {viewStartS_, viewEndS_};
    const double endS = samples_.empty() ? ui_->window->value() : samples_.back().t;
    return {endS - ui_->window->value(), endS};
}

std::pair<double, double> PlotsPanel::valueRange(Plot plot) const {
    return {valueAxes_[plot]->min(), valueAxes_[plot]->max()};
}

QString PlotsPanel::readout(Plot plot) const {
    return readouts_[plot]->text();
}

void PlotsPanel::showReadout(Plot plot, double atS) {
    for (auto* readout : readouts_)
        readout->setText(QString());
    if (samples_.empty())
        return;
    const auto nearest =
        std::min_element(samples_.begin(), samples_.end(), [atS](const Sample& a, const Sample& b) {
            return std::abs(a.t - atS) < std::abs(b.t - atS);
        });
    const Sample& x = *nearest;
    QString text;
    switch (plot) {
        case Position:
            text = x.ballFound ? tr("t %1 s: x %2, y %3 cm; set %4, %5 cm")
                                     .arg(x.t, 0, 'f', 2)
                                     .arg(x.ballX, 0, 'f', 2)
                                     .arg(x.ballY, 0, 'f', 2)
                                     .arg(x.setX, 0, 'f', 2)
                                     .arg(x.setY, 0, 'f', 2)
                               : tr("t %1 s: no ball; set %2, %3 cm")
                                     .arg(x.t, 0, 'f', 2)
                                     .arg(x.setX, 0, 'f', 2)
                                     .arg(x.setY, 0, 'f', 2);
            break;
        case Tilt:
            text = tr("t %1 s: α %2°, β %3°")
                       .arg(x.t, 0, 'f', 2)
                       .arg(x.alpha, 0, 'f', 2)
                       .arg(x.beta, 0, 'f', 2);
            break;
        case Timing:
            text = tr("t %1 s: plate %2, ball %3, tick %4 ms")
                       .arg(x.t, 0, 'f', 2)
                       .arg(x.plateMs, 0, 'f', 2)
                       .arg(x.ballMs, 0, 'f', 2)
                       .arg(x.totalMs, 0, 'f', 2);
            break;
    }
    readouts_[plot]->setText(text);
    readouts_[plot]->setPos(charts_[plot]->plotArea().topLeft() + QPointF(4, 2));
}

void PlotsPanel::zoomTime(double factor, double atS) {
    auto [startS, endS] = timeRange();
    const double spanS = std::clamp((endS - startS) * factor, kLeastTimeSpanS, kKeepS);
    const double share =
        endS > startS ? std::clamp((atS - startS) / (endS - startS), 0.0, 1.0) : 1.0;
    viewStartS_ = atS - share * spanS;
    viewEndS_ = viewStartS_ + spanS;
    following_ = false;
    redraw();
}

void PlotsPanel::pan(Plot plot, double byS, double byValue) {
    const auto [startS, endS] = timeRange();
    viewStartS_ = startS + byS;
    viewEndS_ = endS + byS;
    following_ = false;
    if (byValue != 0.0) {
        if (ui_->autoscale->isChecked())
            ui_->autoscale->setChecked(false);  // takes the ranges on show as the manual ones
        manualRanges_[plot].first += byValue;
        manualRanges_[plot].second += byValue;
    }
    redraw();
}

void PlotsPanel::zoomValues(Plot plot, double factor, double atValue) {
    if (ui_->autoscale->isChecked())
        ui_->autoscale->setChecked(false);
    auto& [low, high] = manualRanges_[plot];
    low = atValue + (low - atValue) * factor;
    high = atValue + (high - atValue) * factor;
    redraw();
}

void PlotsPanel::follow() {
    following_ = true;
    if (ui_->pause->isChecked())
        ui_->pause->setChecked(false);
    if (!ui_->autoscale->isChecked())
        ui_->autoscale->setChecked(true);
    redraw();
}

void PlotsPanel::autoscale(Plot plot, const QVector<QPointF>* series, int count) {
    double low = 1e300, high = -1e300;
    for (int i = 0; i < count; ++i)
        for (const QPointF& p : series[i]) {
            low = std::min(low, p.y());
            high = std::max(high, p.y());
        }
    if (low > high)
        low = high = 0.0;
    const double middle = 0.5 * (low + high);
    const double span = std::max(kLeastSpan[plot], 1.1 * (high - low));
    valueAxes_[plot]->setRange(middle - 0.5 * span, middle + 0.5 * span);
}

void PlotsPanel::redraw() {
    const auto [startS, endS] = timeRange();
    QVector<QPointF> position[4], tilt[2], timing[3];
    for (const Sample& x : samples_) {
        if (x.t < startS || x.t > endS)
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
    }
    for (int i = 0; i < 4; ++i)
        position_[i]->replace(position[i]);
    for (int i = 0; i < 2; ++i)
        tilt_[i]->replace(tilt[i]);
    for (int i = 0; i < 3; ++i)
        timing_[i]->replace(timing[i]);
    for (QValueAxis* axis : timeAxes_)
        axis->setRange(startS, endS);
    if (ui_->autoscale->isChecked()) {
        autoscale(Position, position, 4);
        autoscale(Tilt, tilt, 2);
        autoscale(Timing, timing, 3);
    } else {
        for (int i = 0; i < 3; ++i)
            valueAxes_[i]->setRange(manualRanges_[i].first, manualRanges_[i].second);
    }
}

}  // namespace ballplate::gui
