#pragma once

#include <QWidget>
#include <memory>
#include <random>

#include "loop_host.hpp"

namespace Ui {
class ControlPanel;
}

namespace ballplate::gui {

/// The controller: per-axis gains in deg/cm units, the tilt limit, the setpoint,
/// the path generator, and step and push buttons for testing a tuning on the twin.
class ControlPanel : public QWidget {
    Q_OBJECT
  public:
    explicit ControlPanel(LoopHost& host, QWidget* parent = nullptr);
    ~ControlPanel() override;

    /// A step of the setpoint along x between −5 cm and +5 cm (10 cm once it is at one side).
    void step();
    /// Flicks the twin's ball (a random direction, 15 cm/s).
    void pushBall();
    /// Places a new ball on the twin at a random spot.
    void dropBall();
    /// Applies every value of the gains file at `path` (both axes, the derivative filter and
    /// the estimator) and says so; a file that cannot be read changes nothing and says why.
    bool loadGainsFrom(const QString& path);

    /// What the loop runs, in the operator's words: the point held (and where it comes from),
    /// the path and its lap, the drawn path, or the sequence and its progress.
    static QString runningText(const pipeline::LoopSnapshot& snapshot);

  signals:
    /// The operator disturbed the ball on purpose (push, new ball): settling counts anew.
    void disturbed();

  private:
    // `running` with what the path's laps have taught so far (lapsLearnt < 0: not learnt).
    static QString withLapsLearnt(const QString& running, int lapsLearnt);
    void pushGains();
    void chooseGainsFile();
    void pushTarget();
    void refresh();
    void showSnapshot(const SnapshotPtr& snapshot);

    LoopHost& host_;
    std::unique_ptr<Ui::ControlPanel> ui_;
    bool refreshing_ = false;
    std::mt19937 random_{12345};
};

}  // namespace ballplate::gui
