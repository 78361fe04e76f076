#include "tuning_panel.hpp"

#include <QFileInfo>
#include <QtCharts/QChart>
#include <QtCharts/QLineSeries>
#include <QtCharts/QValueAxis>
#include <cmath>

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/common/units.hpp"
#include "ballplate/config/json_fields.hpp"
#include "ballplate/twin/closed_loop.hpp"
#include "live_stop_dialogs.hpp"
#include "ui_tuning_panel.h"

using namespace QtCharts;

namespace ballplate::gui {
namespace {

constexpr std::uint64_t kPlotSeed = 7;  // the seed the tuner checks its result on

// The ball's x on the 10 cm step, in cm, every 20 ms.
std::vector<QPointF> stepResponse(const config::RigConfig& rig, const twin::TwinParams& twin,
                                  const control::ControllerGains& gains, double durationS) {
    const twin::Scenario step = tuning::stepTest(twin, kPlotSeed, durationS);
    const twin::SimRun run = twin::runClosedLoop(rig, step, gains);
    std::vector<QPointF> points;
    for (std::size_t i = 0; i < run.samples.size(); i += 2)
        points.emplace_back(run.samples[i].timeS, 100.0 * run.samples[i].ball.xM);
    return points;
}

QString figure(const std::optional<double>& value, const char* format) {
    return value ? QString::asprintf(format, *value) : QStringLiteral("–");
}

QString describe(const tuning::Performance& p) {
    return QObject::tr("settles %1, overshoot %2, push %3, hold %4%5")
        .arg(figure(p.stepSettlingS, "%.2f s"), figure(p.stepOvershootPct, "%.1f %%"),
             figure(p.pushSettlingS, "%.2f s"), figure(p.holdRmsMm, "%.2f mm RMS"),
             p.fell ? QObject::tr(", the ball falls") : QString());
}

QString describeGains(const control::ControllerGains& g) {
    QString text = QString::asprintf(
        "Kp %.3f, Ki %.3f, Kd %.3f, derivative filter %.0f ms, prediction "
        "%.0f ms",
        g.x.kpDegPerCm(), g.x.kiDegPerCmS(), g.x.kdDegSPerCm(), 1000.0 * g.x.derivativeFilterS,
        1000.0 * g.estimator.actuationDelayS);
    if (g.moveTiltShare != control::kMoveTiltShare)
        text += QObject::tr(", %1 moves (%2 % of the tilt, not %3 %; %4° per loop delay)")
                    .arg(g.moveTiltShare > control::kMoveTiltShare ? QObject::tr("bolder")
                                                                   : QObject::tr("gentler"))
                    .arg(100.0 * g.moveTiltShare, 0, 'f', 0)
                    .arg(100.0 * control::kMoveTiltShare, 0, 'f', 0)
                    .arg(radToDeg(g.moveTiltPerLoopDelayRad), 0, 'f', 1);
    else if (g.moveTiltPerLoopDelayRad != control::kMoveTiltPerLoopDelayRad)
        text += QObject::tr(", %1 moves (%2° per loop delay, not %3°)")
                    .arg(g.moveTiltPerLoopDelayRad > control::kMoveTiltPerLoopDelayRad
                             ? QObject::tr("brisker")
                             : QObject::tr("gentler"))
                    .arg(radToDeg(g.moveTiltPerLoopDelayRad), 0, 'f', 1)
                    .arg(radToDeg(control::kMoveTiltPerLoopDelayRad), 0, 'f', 1);
    if (g.tiltRateLimitRadPerS)
        text += QObject::tr(", commands turning at most %1°/s (the servos' speed)")
                    .arg(radToDeg(*g.tiltRateLimitRadPerS), 0, 'f', 0);
    return text;
}

}  // namespace

struct TuningPanel::Outcome {
    std::optional<tuning::TuneResult> result;
    QString problem;
    bool cancelled = false;
    std::vector<QPointF> current;
    std::vector<QPointF> proposed;
};

TuningPanel::TuningPanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), host_(host), ui_(std::make_unique<Ui::TuningPanel>()) {
    ui_->setupUi(this);
    auto* chart = new QChart();
    chart->setTitle(tr("10 cm step on the model: ball x (cm)"));
    chart->setMargins(QMargins(2, 2, 2, 2));
    timeAxis_ = new QValueAxis();
    timeAxis_->setTitleText(tr("s"));
    timeAxis_->setLabelFormat("%.1f");
    valueAxis_ = new QValueAxis();
    valueAxis_->setLabelFormat("%.1f");
    chart->addAxis(timeAxis_, Qt::AlignBottom);
    chart->addAxis(valueAxis_, Qt::AlignLeft);
    currentSeries_ = new QLineSeries();
    currentSeries_->setName(tr("gains in use"));
    proposedSeries_ = new QLineSeries();
    proposedSeries_->setName(tr("proposed"));
    for (QLineSeries* series : {currentSeries_, proposedSeries_}) {
        chart->addSeries(series);
        series->attachAxis(timeAxis_);
        series->attachAxis(valueAxis_);
    }
    ui_->responseChart->setChart(chart);
    ui_->responseChart->setRenderHint(QPainter::Antialiasing);

    connect(ui_->fastest, &QCheckBox::toggled, ui_->settle, &QWidget::setDisabled);
    connect(ui_->designButton, &QPushButton::clicked, this, &TuningPanel::design);
    connect(ui_->applyButton, &QPushButton::clicked, this, &TuningPanel::apply);
    connect(ui_->undoButton, &QPushButton::clicked, this, &TuningPanel::undo);
    connect(ui_->twinFileButton, &QPushButton::clicked, this, [this] {
        const QString path =
            chooseFileToOpen(this, tr("Twin parameter file"), {}, tr("Twin files (*.json)"));
        if (path.isEmpty())
            return;
        if (const QString problem = useTwinFile(path); !problem.isEmpty())
            ui_->figures->setText(problem);
    });
}

TuningPanel::~TuningPanel() {
    stopWorker();
}

void TuningPanel::stopWorker() {
    if (cancel_)
        *cancel_ = true;
    if (worker_.joinable())
        worker_.join();
}

QString TuningPanel::useTwinFile(const QString& path) {
    try {
        twin_ = twin::loadTwinParamsFile(path.toStdString());
    } catch (const config::ConfigError& e) {
        return tr("Twin file not used: %1").arg(QString::fromStdString(e.what()));
    }
    ui_->twinLabel->setText(QFileInfo(path).fileName());
    ui_->twinLabel->setToolTip(path);
    ui_->figures->setText(rigFileNote());
    return {};
}

QString TuningPanel::rigFileNote() const {
    const std::vector<std::string> misfits = commission::rigFileMisfits(host_.rig(), twin_);
    if (misfits.empty())
        return {};
    QStringList lines;
    for (const std::string& misfit : misfits)
        lines << QString::fromStdString(misfit).toHtmlEscaped();
    return tr("<b>The rig file is not this twin's</b> (%1): gains designed here suit the rig file "
              "as it is; commissioning with Write writes the rig's own.")
        .arg(lines.join("; "));
}

void TuningPanel::design() {
    if (worker_.joinable()) {  // the button reads Cancel while a design runs
        *cancel_ = true;
        return;
    }
    tuning::TuneRequest request;
    if (!ui_->fastest->isChecked())
        request.settlingS = ui_->settle->value();
    request.overshootPct = ui_->overshoot->value();
    request.current = host_.settings().gains;
    // The loop keeps a core of its own: a design must never slow the plate it tunes.
    request.threads = std::max(1u, std::thread::hardware_concurrency() - 1);
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    ui_->designButton->setText(tr("Cancel"));
    ui_->applyButton->setEnabled(false);
    ui_->progress->setValue(0);
    ui_->figures->setText(tr("Designing: each candidate runs on the model…"));
    const config::RigConfig rig = host_.rig();
    const twin::TwinParams twin = twin_;
    auto cancel = cancel_;
    worker_ = std::thread([this, rig, twin, request, cancel] {
        auto outcome = std::make_shared<Outcome>();
        try {
            outcome->result = tuning::tuneController(rig, twin, request, [this, cancel](double f) {
                QMetaObject::invokeMethod(
                    this, [this, f] { ui_->progress->setValue(static_cast<int>(100 * f)); },
                    Qt::QueuedConnection);
                return !*cancel;
            });
            const double durationS = std::max(4.0, 2.0 * request.settlingS.value_or(1.0) + 2.0);
            outcome->current = stepResponse(rig, twin, request.current, durationS);
            outcome->proposed = stepResponse(rig, twin, outcome->result->chosen.gains, durationS);
        } catch (const tuning::TuneCancelled&) {
            outcome->cancelled = true;
        } catch (const std::exception& e) {
            outcome->problem = QString::fromStdString(e.what());
        } catch (...) {  // the thread's root
            outcome->problem = tr("the tuning stopped on an unknown error");
        }
        if (!*cancel)
            QMetaObject::invokeMethod(
                this, [this, outcome] { finish(outcome); }, Qt::QueuedConnection);
        else
            QMetaObject::invokeMethod(
                this,
                [this] {
                    finish(std::make_shared<Outcome>(Outcome{std::nullopt, {}, true, {}, {}}));
                },
                Qt::QueuedConnection);
    });
}

void TuningPanel::finish(std::shared_ptr<Outcome> outcome) {
    if (worker_.joinable())
        worker_.join();
    ui_->designButton->setText(tr("Design"));
    if (outcome->cancelled || !outcome->result) {
        ui_->figures->setText(outcome->cancelled ? tr("Design cancelled; nothing changed.")
                                                 : tr("Design failed: %1").arg(outcome->problem));
        emit designFinished();
        return;
    }
    result_ = outcome->result;
    plot(outcome->current, outcome->proposed);
    const tuning::TuneResult& r = *result_;
    QString text;
    if (r.met) {
        text = tr("<b>Proposed</b>: %1<br>%2<br><b>In use</b>: %3")
                   .arg(describeGains(r.chosen.gains), describe(r.measured),
                        describe(r.currentMeasured));
        if (!r.notBetterOn.empty()) {
            QStringList tests;
            for (const auto& t : r.notBetterOn)
                tests << QString::fromStdString(t);
            text += tr("<br>Not better than the gains in use on: %1").arg(tests.join(", "));
        }
    } else {
        text = tr("<b>Refused</b>: %1").arg(QString::fromStdString(r.refusal).toHtmlEscaped());
    }
    if (const QString note = rigFileNote(); !note.isEmpty())
        text += "<br>" + note;
    ui_->figures->setText(text);
    ui_->applyButton->setEnabled(r.met);
    ui_->progress->setValue(100);
    emit designFinished();
}

void TuningPanel::plot(const std::vector<QPointF>& current, const std::vector<QPointF>& proposed) {
    currentSeries_->replace(QVector<QPointF>(current.begin(), current.end()));
    proposedSeries_->replace(QVector<QPointF>(proposed.begin(), proposed.end()));
    double low = 0.0, high = 0.0, end = 1.0;
    for (const auto* points : {&current, &proposed}) {
        for (const QPointF& p : *points) {
            low = std::min(low, p.y());
            high = std::max(high, p.y());
            end = std::max(end, p.x());
        }
    }
    timeAxis_->setRange(0.0, end);
    valueAxis_->setRange(low - 0.5, high + 0.5);
}

void TuningPanel::apply() {
    if (!result_ || !result_->met)
        return;
    const control::ControllerGains before = host_.settings().gains;
    const control::ControllerGains proposed = result_->chosen.gains;
    const QString problem =
        host_.changeSettings([&](pipeline::LoopSettings& s) { s.gains = proposed; });
    if (!problem.isEmpty()) {
        ui_->figures->setText(tr("Gains not applied: %1").arg(problem));
        return;
    }
    beforeApply_ = before;
    ui_->undoButton->setEnabled(true);
    ui_->applyButton->setEnabled(false);
}

void TuningPanel::undo() {
    if (!beforeApply_)
        return;
    const control::ControllerGains before = *beforeApply_;
    host_.changeSettings([&](pipeline::LoopSettings& s) { s.gains = before; });
    beforeApply_.reset();
    ui_->undoButton->setEnabled(false);
    ui_->applyButton->setEnabled(result_ && result_->met);
}

}  // namespace ballplate::gui
