#pragma once

#include <QWidget>
#include <memory>

#include "loop_host.hpp"

namespace Ui {
class ManualPanel;
}

namespace ballplate::gui {

/// Jogging the plate by hand: α and β sliders and spin boxes, arrow-key jogging (Home levels),
/// the servo angles and pulses, and the servo trims. Not while the loop balances or is stopped.
class ManualPanel : public QWidget {
    Q_OBJECT
  public:
    explicit ManualPanel(LoopHost& host, QWidget* parent = nullptr);
    ~ManualPanel() override;

    /// Asks for this tilt (degrees); refused, with the reason shown, while the controller runs.
    bool requestTilt(double alphaDeg, double betaDeg);
    /// Levels the plate (also switches the controller off: levelling is always safe).
    void level();
    /// Why jogging is refused while the loop runs as `snapshot` says (empty: it is not).
    QString jogRefusal(const SnapshotPtr& snapshot) const;

  protected:
    void keyPressEvent(QKeyEvent* event) override;

  private:
    void showSnapshot(const SnapshotPtr& snapshot);
    void refresh();
    void pushTrims();

    LoopHost& host_;
    std::unique_ptr<Ui::ManualPanel> ui_;
    bool refreshing_ = false;
};

}  // namespace ballplate::gui
