#pragma once

#include <QObject>
#include <QPointF>
#include <vector>

namespace QtCharts {
class QChartView;
}

namespace ballplate::gui {

/// Mouse work on a row of time plots, as PlotJuggler users expect: the wheel zooms time about
/// the cursor, a drag pans (time, and the plot's values when it moves up or down), Ctrl+wheel
/// zooms a plot's values, a double-click goes back to following the loop, and the cursor's
/// time and plot are reported for a readout. It only reports; the panel owns the ranges.
class PlotNavigator : public QObject {
    Q_OBJECT
  public:
    /// Watches `charts` (their viewports take the mouse).
    PlotNavigator(const std::vector<QtCharts::QChartView*>& charts, QObject* parent = nullptr);

  signals:
    /// Zoom time by `factor` (below 1: in) about `atS`.
    void zoomTime(double factor, double atS);
    /// Zoom chart `chart`'s values by `factor` about `atValue`.
    void zoomValues(int chart, double factor, double atValue);
    /// Pan time by `byS` and chart `chart`'s values by `byValue` (both in data units).
    void pan(int chart, double byS, double byValue);
    /// The cursor is over chart `chart` at time `atS` (a negative chart: it left them all).
    void hovered(int chart, double atS);
    /// Back to following the loop.
    void followAgain();

  protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

  private:
    int chartOf(QObject* viewport) const;
    // The data point under `px` (viewport pixels) in chart `chart`.
    QPointF valueAt(int chart, const QPointF& px) const;

    std::vector<QtCharts::QChartView*> charts_;
    int dragging_ = -1;
    QPointF dragFromPx_;
};

}  // namespace ballplate::gui
