#pragma once

#include <QWidget>
#include <deque>
#include <memory>
#include <optional>

#include "loop_host.hpp"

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
/// scrolling window (pausable), with a small stats box.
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

  private:
    struct Sample {
        double t, ballX, ballY, setX, setY, alpha, beta, plateMs, ballMs, totalMs;
        bool ballFound;
    };
    void add(const SnapshotPtr& snapshot);
    void redraw();
    void updateStats(const pipeline::LoopSnapshot& latest);

    std::unique_ptr<Ui::PlotsPanel> ui_;
    std::deque<Sample> samples_;
    std::array<QtCharts::QLineSeries*, 4> position_{};
    std::array<QtCharts::QLineSeries*, 2> tilt_{};
    std::array<QtCharts::QLineSeries*, 3> timing_{};
    std::array<QtCharts::QValueAxis*, 3> timeAxes_{};
    std::array<QtCharts::QValueAxis*, 3> valueAxes_{};
    Stats stats_;
    std::optional<double> lastStepS_;
    double lastSetX_ = 0.0, lastSetY_ = 0.0;
    double lastOutsideS_ = 0.0;
    bool restartSettling_ = false;
    bool movingTarget_ = false;  // the setpoint moves (a path): settling does not apply
};

}  // namespace ballplate::gui
