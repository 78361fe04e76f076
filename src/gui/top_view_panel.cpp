#include "top_view_panel.hpp"

#include <QFontMetricsF>
#include <QPainter>
#include <array>
#include <cmath>

#include "ballplate/common/units.hpp"
#include "ballplate/control/move_planner.hpp"
#include "ballplate/pipeline/control_loop.hpp"
#include "ballplate/vision/top_view.hpp"
#include "image_convert.hpp"
#include "ui_top_view_panel.h"

namespace ballplate::gui {
namespace {

constexpr int kLabelPx = 13;  // a target's number on screen

constexpr double kClickPx = 6.0;         // a press that moved less than this is a click
constexpr double kPathSpacingM = 0.005;  // drawn points closer than this add nothing

QPointF topPixel(double xM, double yM) {
    const cv::Point2d p = vision::topViewPixel({xM, yM});
    return {p.x, p.y};
}

QImage blankPlate() {
    QImage image(vision::kTopViewSidePx, vision::kTopViewSidePx, QImage::Format_RGB888);
    image.fill(QColor(40, 40, 40));
    return image;
}

}  // namespace

TopViewPanel::TopViewPanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), host_(host), ui_(std::make_unique<Ui::TopViewPanel>()) {
    ui_->setupUi(this);
    ui_->view->setMinimumSize(160, 160);
    ui_->view->setImage(blankPlate());
    ui_->view->setOverlayPainter([this](QPainter& p) { paintOverlay(p); });
    connect(&host_, &LoopHost::snapshotReady, this, &TopViewPanel::showSnapshot);
    connect(ui_->view, &ImageView::pressed, this, [this](QPointF px) { stroke_ = {px}; });
    connect(ui_->view, &ImageView::dragged, this, [this](QPointF px) {
        if (!stroke_.empty()) {
            stroke_.push_back(px);
            ui_->view->update();
        }
    });
    connect(ui_->view, &ImageView::released, this, &TopViewPanel::finishStroke);
    ui_->view->setMouseTracking(true);
    connect(ui_->view, &ImageView::hovered, this, &TopViewPanel::previewMove);
    connect(ui_->clearPath, &QPushButton::clicked, this, [this] {
        host_.changeSettings([](pipeline::LoopSettings& s) { s.target.drawnPath.clear(); });
        emit targetChanged();
    });
    connect(ui_->runSequence, &QPushButton::clicked, this, [this] {
        if (const QString problem = runSequence(); !problem.isEmpty())
            showDraft(problem);
    });
    connect(ui_->clearSequence, &QPushButton::clicked, this, [this] {
        draft_.clear();
        host_.changeSettings([](pipeline::LoopSettings& s) { s.target.sequence.clear(); });
        showDraft();
        emit targetChanged();
    });
    connect(ui_->targetKind, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
        for (QWidget* w :
             {static_cast<QWidget*>(ui_->targetRadius), static_cast<QWidget*>(ui_->targetPeriod),
              static_cast<QWidget*>(ui_->targetLaps)})
            w->setEnabled(i > 0);
    });
    connect(ui_->pathSpeed, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            [this](double cmPerS) {
                host_.changeSettings(
                    [&](pipeline::LoopSettings& s) { s.target.drawnPathSpeedMps = cmToM(cmPerS); });
            });
}

TopViewPanel::~TopViewPanel() = default;

ImageView* TopViewPanel::view() const {
    return ui_->view;
}

QString TopViewPanel::previewMove(QPointF px) {
    const cv::Point2d to = vision::topViewToPlate({px.x(), px.y()});
    const SnapshotPtr s = host_.latest();
    const auto limits = pipeline::moveLimitsFor(host_.rig(), host_.settings().plannedMoves);
    QString text;
    if (!s) {
        text = tr("–");
    } else if (std::hypot(to.x, to.y) > host_.rig().geometry.plateRadiusM) {
        text = tr("off the plate");
    } else {
        const control::PathPoint from{s->setpoint.xM, s->setpoint.yM};
        const double cm = 100.0 * std::hypot(to.x - from.xM, to.y - from.yM);
        // Within a few camera noise widths of the setpoint a click moves nothing.
        constexpr double kNoMoveCm = 0.2;
        if (cm < kNoMoveCm) {
            text = tr("The setpoint is here");
        } else if (!limits) {
            text = tr("A click here: a plain step of %1 cm").arg(cm, 0, 'f', 1);
        } else {
            const control::PlannedMove move(
                from, {to.x, to.y}, 0.0,
                host_.settings().gains.movesFor(*limits, s->moveLoopDelayS));
            text = tr("A click here: a %1 s move of %2 cm")
                       .arg(move.durationS(), 0, 'f', 2)
                       .arg(cm, 0, 'f', 1);
        }
    }
    ui_->movePreview->setText(text);
    return text;
}

void TopViewPanel::finishStroke(QPointF lastPx) {
    if (stroke_.empty())
        return;
    stroke_.push_back(lastPx);
    double travelled = 0.0;
    for (std::size_t i = 1; i < stroke_.size(); ++i)
        travelled +=
            std::hypot(stroke_[i].x() - stroke_[i - 1].x(), stroke_[i].y() - stroke_[i - 1].y());
    const double limitM = reachM();
    auto onPlate = [&](QPointF px) {
        cv::Point2d p = vision::topViewToPlate({px.x(), px.y()});
        const double r = std::hypot(p.x, p.y);
        if (r > limitM)
            p *= limitM / r;
        return control::PathPoint{p.x, p.y};
    };
    if (travelled < kClickPx && ui_->addTargets->isChecked()) {
        addTarget(onPlate(stroke_.front()));
    } else if (travelled < kClickPx) {
        const control::PathPoint p = onPlate(stroke_.front());
        host_.changeSettings([&](pipeline::LoopSettings& s) {
            s.target.point.xM = p.xM;
            s.target.point.yM = p.yM;
            s.target.trajectory.reset();
            s.target.drawnPath.clear();
            s.target.sequence.clear();
        });
    } else {
        std::vector<control::PathPoint> path;
        for (const QPointF& px : stroke_) {
            const control::PathPoint p = onPlate(px);
            if (path.empty() ||
                std::hypot(p.xM - path.back().xM, p.yM - path.back().yM) >= kPathSpacingM)
                path.push_back(p);
        }
        const double speed = cmToM(ui_->pathSpeed->value());
        host_.changeSettings([&](pipeline::LoopSettings& s) {
            s.target.trajectory.reset();
            s.target.sequence.clear();
            s.target.drawnPath = path;
            s.target.drawnPathSpeedMps = speed;
        });
    }
    stroke_.clear();
    ui_->view->update();
    emit targetChanged();
}

double TopViewPanel::reachM() const {
    return host_.rig().geometry.plateRadiusM - 2.0 * host_.rig().ballRadiusM;
}

void TopViewPanel::addTarget(control::PathPoint at) {
    control::SequenceTarget target;
    target.point = at;
    target.toleranceM = cmToM(ui_->sequenceTolerance->value());
    target.dwellS = ui_->sequenceDwell->value();
    target.timeoutS = ui_->sequenceTimeout->value();
    const int kind = ui_->targetKind->currentIndex();
    if (kind > 0) {
        control::TrajectorySpec path;
        path.kind =
            std::array{control::TrajectoryKind::Circle, control::TrajectoryKind::FigureEight,
                       control::TrajectoryKind::Square}[kind - 1];
        path.centreXM = at.xM;
        path.centreYM = at.yM;
        path.radiusM = cmToM(ui_->targetRadius->value());
        path.periodS = ui_->targetPeriod->value();
        for (const auto& p : control::trajectoryOutline(path)) {
            if (std::hypot(p.xM, p.yM) > reachM()) {
                showDraft(tr("a %1 of %2 cm round that point leaves the plate")
                              .arg(ui_->targetKind->currentText())
                              .arg(ui_->targetRadius->value(), 0, 'f', 1));
                return;
            }
        }
        target.path = path;
        target.laps = ui_->targetLaps->value();
        // A path is done after its laps; the time-out is what it may take beyond them.
        target.timeoutS += target.laps * path.periodS;
    }
    draft_.push_back(target);
    showDraft();
}

QString TopViewPanel::runSequence() {
    if (draft_.empty())
        return tr("Click targets on the plate first");
    const std::vector<control::SequenceTarget> targets = draft_;
    const QString problem = host_.changeSettings([&](pipeline::LoopSettings& s) {
        s.target.trajectory.reset();
        s.target.drawnPath.clear();
        s.target.sequence = targets;
    });
    if (problem.isEmpty()) {
        draft_.clear();
        showDraft();
        emit targetChanged();
    }
    return problem;
}

std::vector<control::SequenceTarget> TopViewPanel::sequenceToKeep() const {
    return draft_.empty() ? host_.settings().target.sequence : draft_;
}

void TopViewPanel::setDraftTargets(std::vector<control::SequenceTarget> targets) {
    draft_ = std::move(targets);
    showDraft();
}

void TopViewPanel::showDraft(const QString& problem) {
    ui_->runSequence->setEnabled(!draft_.empty());
    // Once a draft runs it is the loop's sequence: the list then says so, not "no targets".
    const QString list = !draft_.empty() ? tr("%n target(s) to run", "", int(draft_.size()))
                         : host_.settings().target.sequence.empty()
                             ? tr("no targets: click the top view to add some")
                             : tr("the sequence runs; click to plan another");
    ui_->sequenceList->setText(problem.isEmpty() ? list : list + tr(" (%1)").arg(problem));
    ui_->view->update();
}

void TopViewPanel::showSequence(const pipeline::LoopSnapshot& s) {
    if (s.sequenceTargets == 0) {
        ui_->sequenceState->setText(tr("No sequence running"));
    } else if (s.sequenceFinished) {
        ui_->sequenceState->setText(s.sequenceSucceeded
                                        ? tr("Sequence done: %1 targets in %2 s")
                                              .arg(s.sequenceTargets)
                                              .arg(s.sequenceElapsedS, 0, 'f', 1)
                                        : tr("Sequence over, some targets given up (%1 s)")
                                              .arg(s.sequenceElapsedS, 0, 'f', 1));
    } else {
        ui_->sequenceState->setText(
            tr("Target %1 of %2, %3 s on it%4")
                .arg(s.sequenceIndex + 1)
                .arg(s.sequenceTargets)
                .arg(s.sequenceTargetS, 0, 'f', 1)
                .arg(s.sequenceSucceeded ? QString() : tr("; one was given up")));
    }
}

QWidget* TopViewPanel::takeSequenceControls() {
    ui_->outer->removeWidget(ui_->sequenceGroup);
    ui_->sequenceGroup->setTitle(QString());  // its dock names it
    return ui_->sequenceGroup;
}

void TopViewPanel::showSnapshot(const SnapshotPtr& s) {
    if (!ui_->sequenceGroup->visibleRegion().isEmpty())
        showSequence(*s);
    if (visibleRegion().isEmpty())
        return;  // hidden, or a tab behind another
    shown_ = s;
    if (s->plateFound && s->camera && !s->frame.empty()) {
        vision::PlateObservation plate;
        plate.found = true;
        plate.rvec = s->plateRvec;
        plate.tvec = s->plateTvec;
        ui_->view->setImage(
            toQImage(vision::renderTopView(s->frame, plate, host_.assets().board, *s->camera)));
    } else {
        ui_->view->setImage(blankPlate());
    }
}

void TopViewPanel::drawLabel(QPainter& p, QPointF at, const QString& text, QColor colour) const {
    // The overlay is drawn in the image's 600 px and shown scaled: the label is sized for the
    // screen (13 px, bold) and boxed dark, so it reads on the white plate at any size.
    const double scale = std::max(1e-6, p.transform().m11());
    QFont font = p.font();
    font.setBold(true);
    font.setPixelSize(std::max(1, qRound(kLabelPx / scale)));
    p.save();
    p.setFont(font);
    const QRectF box = QFontMetricsF(font).boundingRect(text).translated(at).adjusted(
        -3 / scale, -1 / scale, 3 / scale, 1 / scale);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0, 0, 0, 190));
    p.drawRoundedRect(box, 3 / scale, 3 / scale);
    p.setPen(colour);
    p.drawText(at, text);
    p.restore();
    labelsShown_.push_back(p.transform().mapRect(box).toAlignedRect());
}

void TopViewPanel::paintOverlay(QPainter& p) const {
    const double radiusPx = host_.rig().geometry.plateRadiusM * vision::kTopViewPxPerM;
    const QPointF centre = topPixel(0, 0);
    p.setPen(QPen(QColor(60, 220, 60), 2));
    p.drawEllipse(centre, radiusPx, radiusPx);
    const auto& target = host_.settings().target;
    QPolygonF path;
    for (const auto& point : target.outline())
        path << topPixel(point.xM, point.yM);
    if (path.size() > 1) {
        p.setPen(QPen(QColor(255, 255, 0), 2, Qt::DashLine));
        p.drawPolygon(path);
    }
    // Sequence targets: the running ones in cyan, the clicked ones (not yet running) in white,
    // each numbered in the order they will be reached; a path is drawn as one lap of it.
    labelsShown_.clear();
    auto drawTargets = [&](const std::vector<control::SequenceTarget>& targets, QColor colour) {
        int n = 1;
        for (const auto& t : targets) {
            const QPointF at = t.path ? topPixel(t.path->centreXM, t.path->centreYM)
                                      : topPixel(t.point.xM, t.point.yM);
            p.setPen(QPen(colour, 2));
            if (t.path) {
                QPolygonF lap;
                for (const auto& point : control::trajectoryOutline(*t.path))
                    lap << topPixel(point.xM, point.yM);
                p.drawPolygon(lap);
                drawLabel(p, at + QPointF(4, -4), tr("%1 (×%2)").arg(n++).arg(t.laps), colour);
            } else {
                p.drawEllipse(at, 9.0, 9.0);
                drawLabel(p, at + QPointF(11, -11), QString::number(n++), colour);
            }
        }
    };
    drawTargets(target.sequence, QColor(0, 220, 255));
    drawTargets(draft_, Qt::white);
    if (stroke_.size() > 1) {
        p.setPen(QPen(QColor(255, 200, 0), 2));
        p.drawPolyline(stroke_.data(), static_cast<int>(stroke_.size()));
    }
    if (shown_) {
        p.setPen(QPen(Qt::magenta, 3));
        const QPointF sp = topPixel(shown_->setpoint.xM, shown_->setpoint.yM);
        p.drawLine(sp - QPointF(12, 0), sp + QPointF(12, 0));
        p.drawLine(sp - QPointF(0, 12), sp + QPointF(0, 12));
        if (shown_->ballFound) {
            const double r = host_.rig().ballRadiusM * vision::kTopViewPxPerM;
            p.setPen(QPen(QColor(255, 60, 200), 3));
            p.drawEllipse(topPixel(shown_->ballXM, shown_->ballYM), r, r);
        }
    }
}

}  // namespace ballplate::gui
