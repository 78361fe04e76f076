#include "plot_navigator.hpp"

#include <QMouseEvent>
#include <QWheelEvent>
#include <QtCharts/QChartView>
#include <cmath>

namespace ballplate::gui {
namespace {

constexpr double kZoomPerNotch = 0.8;  // one wheel notch shows 80 % of the span

}  // namespace

PlotNavigator::PlotNavigator(const std::vector<QtCharts::QChartView*>& charts, QObject* parent)
    : QObject(parent), charts_(charts) {
    for (QtCharts::QChartView* chart : charts_) {
        chart->viewport()->installEventFilter(this);
        chart->viewport()->setMouseTracking(true);
        chart->setDragMode(QGraphicsView::NoDrag);
    }
}

int PlotNavigator::chartOf(QObject* viewport) const {
    for (std::size_t i = 0; i < charts_.size(); ++i) {
        if (charts_[i]->viewport() == viewport)
            return static_cast<int>(i);
    }
    return -1;
}

QPointF PlotNavigator::valueAt(int chart, const QPointF& px) const {
    QtCharts::QChartView* view = charts_[chart];
    return view->chart()->mapToValue(view->chart()->mapFromScene(view->mapToScene(px.toPoint())));
}

bool PlotNavigator::eventFilter(QObject* watched, QEvent* event) {
    const int chart = chartOf(watched);
    if (chart < 0)
        return QObject::eventFilter(watched, event);
    switch (event->type()) {
        case QEvent::Wheel: {
            auto* wheel = static_cast<QWheelEvent*>(event);
            const double notches = wheel->angleDelta().y() / 120.0;
            if (notches == 0.0)
                return true;
            const double factor = std::pow(kZoomPerNotch, notches);
            const QPointF at = valueAt(chart, wheel->position());
            if (wheel->modifiers() & Qt::ControlModifier)
                emit zoomValues(chart, factor, at.y());
            else
                emit zoomTime(factor, at.x());
            return true;  // the panel's scroll area must not scroll as well
        }
        case QEvent::MouseButtonPress: {
            auto* mouse = static_cast<QMouseEvent*>(event);
            if (mouse->button() != Qt::LeftButton)
                break;
            dragging_ = chart;
            dragFromPx_ = mouse->localPos();
            return true;
        }
        case QEvent::MouseMove: {
            auto* mouse = static_cast<QMouseEvent*>(event);
            const QPointF here = valueAt(chart, mouse->localPos());
            if (dragging_ == chart) {
                const QPointF from = valueAt(chart, dragFromPx_);
                // What was under the mouse stays under it.
                emit pan(chart, from.x() - here.x(), from.y() - here.y());
                dragFromPx_ = mouse->localPos();
            }
            emit hovered(chart, valueAt(chart, mouse->localPos()).x());
            return true;
        }
        case QEvent::MouseButtonRelease:
            dragging_ = -1;
            return true;
        case QEvent::MouseButtonDblClick:
            dragging_ = -1;
            emit followAgain();
            return true;
        case QEvent::Leave:
            emit hovered(-1, 0.0);
            break;
        default:
            break;
    }
    return QObject::eventFilter(watched, event);
}

}  // namespace ballplate::gui
