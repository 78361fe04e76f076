#pragma once

#include <QImage>
#include <QTransform>
#include <QWidget>
#include <functional>

namespace ballplate::gui {

/// Shows an image scaled to fit (aspect kept) with an overlay drawn in image pixels, and
/// reports mouse presses, drags and releases in image pixels.
class ImageView : public QWidget {
    Q_OBJECT
  public:
    using OverlayPainter = std::function<void(QPainter&)>;

    explicit ImageView(QWidget* parent = nullptr);

    /// The picture to show (shared, not copied).
    void setImage(const QImage& image);
    /// A picture scaled down for display from one of `fullSize`: overlays, clicks and
    /// imageToWidget() stay in the full image's pixels.
    void setImage(const QImage& image, const QSize& fullSize);
    /// The image's size in the pixels overlays and clicks use.
    QSize fullSize() const { return fullSize_; }
    const QImage& image() const { return image_; }
    /// Draws over the image; the painter is already in image pixel coordinates.
    void setOverlayPainter(OverlayPainter painter) { overlay_ = std::move(painter); }
    /// Image pixels → widget pixels for the current size.
    QTransform imageToWidget() const;
    QSize sizeHint() const override { return {640, 360}; }

  signals:
    void pressed(QPointF imagePx);
    void dragged(QPointF imagePx);
    void released(QPointF imagePx);
    /// The mouse moved over the image with no button down (needs mouse tracking on).
    void hovered(QPointF imagePx);

  protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;

  private:
    QPointF toImage(const QPointF& widgetPx) const;

    QImage image_;
    QSize fullSize_;
    OverlayPainter overlay_;
};

}  // namespace ballplate::gui
