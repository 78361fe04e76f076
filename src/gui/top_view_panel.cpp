#include "top_view_panel.hpp"

#include <QPainter>
#include <cmath>

#include "ballplate/common/units.hpp"
#include "ballplate/vision/top_view.hpp"
#include "image_convert.hpp"
#include "ui_top_view_panel.h"

namespace ballplate::gui {
namespace {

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
    ui_->view->setMinimumSize(300, 300);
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
    connect(ui_->clearPath, &QPushButton::clicked, this, [this] {
        host_.changeSettings([](pipeline::LoopSettings& s) { s.target.drawnPath.clear(); });
        emit targetChanged();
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

void TopViewPanel::finishStroke(QPointF lastPx) {
    if (stroke_.empty())
        return;
    stroke_.push_back(lastPx);
    double travelled = 0.0;
    for (std::size_t i = 1; i < stroke_.size(); ++i)
        travelled +=
            std::hypot(stroke_[i].x() - stroke_[i - 1].x(), stroke_[i].y() - stroke_[i - 1].y());
    const double limitM = host_.rig().geometry.plateRadiusM - 2.0 * host_.rig().ballRadiusM;
    auto onPlate = [&](QPointF px) {
        cv::Point2d p = vision::topViewToPlate({px.x(), px.y()});
        const double r = std::hypot(p.x, p.y);
        if (r > limitM)
            p *= limitM / r;
        return control::PathPoint{p.x, p.y};
    };
    if (travelled < kClickPx) {
        const control::PathPoint p = onPlate(stroke_.front());
        host_.changeSettings([&](pipeline::LoopSettings& s) {
            s.target.point.xM = p.xM;
            s.target.point.yM = p.yM;
            s.target.trajectory.reset();
            s.target.drawnPath.clear();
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
            s.target.drawnPath = path;
            s.target.drawnPathSpeedMps = speed;
        });
    }
    stroke_.clear();
    ui_->view->update();
    emit targetChanged();
}

void TopViewPanel::showSnapshot(const SnapshotPtr& s) {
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
