#pragma once

#include <QWidget>
#include <memory>

#include "loop_host.hpp"

namespace Ui {
class CameraPanel;
}

namespace ballplate::gui {

class ImageView;

/// The live camera image with the loop's overlays, each one switchable.
class CameraPanel : public QWidget {
    Q_OBJECT
  public:
    explicit CameraPanel(LoopHost& host, QWidget* parent = nullptr);
    ~CameraPanel() override;
    ImageView* view() const;

  signals:
    /// The operator clicked this image pixel (of the snapshot shown).
    void pixelClicked(QPointF imagePx, ballplate::gui::SnapshotPtr shown);

  private:
    void showSnapshot(const SnapshotPtr& snapshot);
    void paintOverlay(QPainter& painter) const;

    std::unique_ptr<Ui::CameraPanel> ui_;
    SnapshotPtr shown_;
};

}  // namespace ballplate::gui
