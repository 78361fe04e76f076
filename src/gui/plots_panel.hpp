#pragma once

#include <QWidget>
#include <deque>
#include <memory>
#include <optional>

#include "loop_host.hpp"

class QGraphicsSimpleTextItem;

namespace QtCharts {
class QChart;
class QLineSeries;
class QValueAxis;
}  // namespace QtCharts

namespace Ui {
class PlotsPanel;
}

namespace ballplate::gui {

/// Ball x and y against the setpoint, the tilt commands and the loop's stage timings over a
/// scrolling window: pausable, zoomed and panned with the mouse (also while paused), each plot
/// autoscaled to its data, a cursor readout, and a line of stats.
class PlotsPanel : public QWidget {
    Q_OBJECT
  public:
    explicit PlotsPanel(LoopHost& host, QWidget* parent = nullptr);
    ~PlotsPanel() override;

    /// The stats box's numbers, for the status bar and tests.
    struct Stats {
        std::optional<double> rmsErrorMm;  ///< over the window; none without a ball seen
        /// After the last step, once the ball has stayed within 5 mm for 0.5 s; none while the
        /// target moves.
        std::optional<double> settlingS;
        double fps = 0.0;
        double plateMs = 0.0, ballMs = 0.0, controlMs = 0.0, endToEndMs = 0.0;
    };
    Stats stats() const { return stats_; }
    /// Settling is timed from now (the ball was pushed or dropped on purpose).
    void restartSettling() { restartSettling_ = true; }

    /// The plots in order: ball and setpoint, tilt command, loop timing.
    enum Plot { Position, Tilt, Timing };
    /// True while the plots follow the loop's latest data at the window's length (not zoomed,
    /// panned or paused).
    bool following() const { return following_; }
    /// The time the plots show, [start, end] in seconds of loop clock.
    std::pair<double, double> timeRange() const;
    /// A plot's vertical range.
    std::pair<double, double> valueRange(Plot plot) const;
    /// What the cursor readout of `plot` says (empty while the cursor is elsewhere).
    QString readout(Plot plot) const;
    /// The readout for the cursor at `atS` over `plot`: the nearest sample's values.
    void showReadout(Plot plot, double atS);
    /// Zooms time by `factor` about `atS` (what the wheel does); stops following.
    void zoomTime(double factor, double atS);
    /// Pans time by `byS` and `plot`'s values by `byValue` (what a drag does).
    void pan(Plot plot, double byS, double byValue);
    /// Zooms `plot`'s values by `factor` about `atValue` (Ctrl+wheel); autoscale goes off.
    void zoomValues(Plot plot, double factor, double atValue);
    /// Back to the latest data at the window's length, autoscaled.
    void follow();

  private:
    struct Sample {
        double t, ballX, ballY, setX, setY, alpha, beta, plateMs, ballMs, totalMs;
        bool ballFound;
    };
    void add(const SnapshotPtr& snapshot);
    void redraw();
    // Fits `plot`'s values to the data on show (with a little room, never narrower than a
    // span that keeps the hold noise readable).
    void autoscale(Plot plot, const QVector<QPointF>* series, int count);
    void updateStats(const pipeline::LoopSnapshot& latest);

    std::unique_ptr<Ui::PlotsPanel> ui_;
    std::deque<Sample> samples_;
    std::array<QtCharts::QLineSeries*, 4> position_{};
    std::array<QtCharts::QLineSeries*, 2> tilt_{};
    std::array<QtCharts::QLineSeries*, 3> timing_{};
    std::array<QtCharts::QValueAxis*, 3> timeAxes_{};
    std::array<QtCharts::QValueAxis*, 3> valueAxes_{};
    std::array<QtCharts::QChart*, 3> charts_{};
    std::array<QGraphicsSimpleTextItem*, 3> readouts_{};
    bool following_ = true;
    double viewStartS_ = 0.0, viewEndS_ = 10.0;  // the time on show when not following
    std::array<std::pair<double, double>, 3> manualRanges_{};  // values set by hand
    Stats stats_;
    std::optional<double> lastStepS_;
    double lastSetX_ = 0.0, lastSetY_ = 0.0;
    double lastOutsideS_ = 0.0;
    bool restartSettling_ = false;
    bool movingTarget_ = false;  // the setpoint moves (a path): settling does not apply
};

}  // namespace ballplate::gui
