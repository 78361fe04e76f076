#pragma once

#include <QWidget>
#include <memory>

#include "loop_host.hpp"

class QSlider;
class QSpinBox;

namespace Ui {
class DetectionPanel;
}

namespace ballplate::gui {

/// Ball detection tuning: the HSV window, erode and dilate, radius limits, the live mask, a
/// colour picked by clicking the ball, and save and load of these settings.
class DetectionPanel : public QWidget {
    Q_OBJECT
  public:
    explicit DetectionPanel(LoopHost& host, QWidget* parent = nullptr);
    ~DetectionPanel() override;

    /// If picking is armed, takes the ball's colour around `imagePx` of `shown`.
    void pickColour(QPointF imagePx, const SnapshotPtr& shown);
    /// Shows the loop's current detection settings.
    void refresh();
    /// Asks the loop for the ball mask (it costs the loop time) only while it can be seen.
    void setMaskWanted(bool wanted);

  private:
    void push();
    void showSnapshot(const SnapshotPtr& snapshot);
    void pair(QSlider* slider, QSpinBox* spin);

    LoopHost& host_;
    std::unique_ptr<Ui::DetectionPanel> ui_;
    bool refreshing_ = false;
};

}  // namespace ballplate::gui
