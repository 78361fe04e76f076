#include "camera_panel.hpp"

#include <QPainter>
#include <QPainterPath>

#include "image_convert.hpp"
#include "ui_camera_panel.h"

namespace ballplate::gui {
namespace {

QPointF qt(const cv::Point2f& p) {
    return {p.x, p.y};
}

}  // namespace

CameraPanel::CameraPanel(LoopHost& host, QWidget* parent)
    : QWidget(parent), ui_(std::make_unique<Ui::CameraPanel>()) {
    ui_->setupUi(this);
    ui_->view->setOverlayPainter([this](QPainter& p) { paintOverlay(p); });
    connect(&host, &LoopHost::snapshotReady, this, &CameraPanel::showSnapshot);
    connect(ui_->view, &ImageView::pressed, this,
            [this](QPointF px) { emit pixelClicked(px, shown_); });
    for (QCheckBox* box : {ui_->showMarkers, ui_->showAxes, ui_->showOutline, ui_->showBall,
                           ui_->showSetpoint, ui_->showPath})
        connect(box, &QCheckBox::toggled, ui_->view, qOverload<>(&QWidget::update));
}

CameraPanel::~CameraPanel() = default;

ImageView* CameraPanel::view() const {
    return ui_->view;
}

void CameraPanel::showSnapshot(const SnapshotPtr& snapshot) {
    if (visibleRegion().isEmpty())
        return;  // a hidden panel (or a tab behind another) costs nothing
    shown_ = snapshot;
    const QSize full(snapshot->frame.cols, snapshot->frame.rows);
    ui_->view->setImage(toQImage(snapshot->frame, ui_->view->size() * devicePixelRatioF()), full);
}

void CameraPanel::paintOverlay(QPainter& p) const {
    if (!shown_)
        return;
    const pipeline::ImageOverlay& o = shown_->overlay;
    const double line = std::max(1.5, shown_->frame.cols / 500.0);
    if (ui_->showMarkers->isChecked()) {
        p.setPen(QPen(QColor(0, 200, 255), line));
        for (const auto& marker : o.markerCorners) {
            QPolygonF polygon;
            for (const auto& c : marker)
                polygon << qt(c);
            p.drawPolygon(polygon);
        }
        p.setPen(QPen(QColor(255, 140, 0), line));
        for (const auto& c : o.boardCorners)
            p.drawEllipse(qt(c), 3 * line, 3 * line);
    }
    if (ui_->showOutline->isChecked() && !o.plateOutline.empty()) {
        p.setPen(QPen(QColor(60, 220, 60), line));
        QPolygonF polygon;
        for (const auto& c : o.plateOutline)
            polygon << qt(c);
        p.drawPolygon(polygon);
    }
    if (ui_->showAxes->isChecked() && o.axesValid) {
        const QColor colours[] = {Qt::red, Qt::green, Qt::blue};
        for (int i = 0; i < 3; ++i) {
            p.setPen(QPen(colours[i], 2 * line));
            p.drawLine(qt(o.axes[0]), qt(o.axes[i + 1]));
        }
    }
    if (ui_->showPath->isChecked() && o.path.size() > 1) {
        p.setPen(QPen(QColor(255, 255, 0, 180), line, Qt::DashLine));
        QPolygonF polygon;
        for (const auto& c : o.path)
            polygon << qt(c);
        p.drawPolygon(polygon);
    }
    if (ui_->showSetpoint->isChecked() && o.setpointValid) {
        p.setPen(QPen(Qt::magenta, 2 * line));
        const QPointF s = qt(o.setpoint);
        p.drawLine(s - QPointF(12, 0), s + QPointF(12, 0));
        p.drawLine(s - QPointF(0, 12), s + QPointF(0, 12));
    }
    if (ui_->showBall->isChecked() && o.ballFound) {
        p.setPen(QPen(QColor(255, 60, 200), 2 * line));
        p.drawEllipse(qt(o.ballCentre), o.ballRadiusPx, o.ballRadiusPx);
    }
}

}  // namespace ballplate::gui
