#pragma once

#include <QElapsedTimer>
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

    /// The blob found is far smaller than the whole ball would be there: the mask keeps only a
    /// part of it (a highlight, one side), and its centre is not the ball's.
    static bool onlyPartOfTheBall(const pipeline::LoopSnapshot& snapshot);
    /// The detection's state in words: found (and how whole), only a part, or why not.
    static QString ballStateText(const pipeline::LoopSnapshot& snapshot);
    /// Below this share of the whole ball's radius a blob is only a part of it.
    static constexpr float kPartOfTheBall = 0.6f;

  private:
    void push();
    void showSnapshot(const SnapshotPtr& snapshot);
    void pair(QSlider* slider, QSpinBox* spin);

    LoopHost& host_;
    std::unique_ptr<Ui::DetectionPanel> ui_;
    bool refreshing_ = false;
    bool picked_ = false;  // "Picked …" is on show
    QElapsedTimer pickedAt_;
};

}  // namespace ballplate::gui
