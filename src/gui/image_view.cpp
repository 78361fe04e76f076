#include "image_view.hpp"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>

namespace ballplate::gui {

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    setMinimumSize(160, 120);
}

void ImageView::setImage(const QImage& image) {
    setImage(image, image.size());
}

void ImageView::setImage(const QImage& image, const QSize& fullSize) {
    image_ = image;
    fullSize_ = fullSize;
    update();
}

QTransform ImageView::imageToWidget() const {
    if (image_.isNull())
        return {};
    const double scale =
        std::min(width() / double(fullSize_.width()), height() / double(fullSize_.height()));
    const double dx = (width() - fullSize_.width() * scale) / 2.0;
    const double dy = (height() - fullSize_.height() * scale) / 2.0;
    return QTransform(scale, 0, 0, scale, dx, dy);
}

QPointF ImageView::toImage(const QPointF& widgetPx) const {
    return imageToWidget().inverted().map(widgetPx);
}

void ImageView::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    painter.fillRect(rect(), QColor(32, 32, 32));
    if (image_.isNull()) {
        painter.setPen(Qt::lightGray);
        painter.drawText(rect(), Qt::AlignCenter, tr("no image"));
        return;
    }
    painter.setRenderHint(QPainter::SmoothPixmapTransform);
    painter.setTransform(imageToWidget());
    painter.drawImage(QRectF(QPointF(0, 0), QSizeF(fullSize_)), image_);
    if (overlay_) {
        painter.setRenderHint(QPainter::Antialiasing);
        overlay_(painter);
    }
}

void ImageView::mousePressEvent(QMouseEvent* event) {
    if (event->button() == Qt::LeftButton && !image_.isNull())
        emit pressed(toImage(event->localPos()));
}

void ImageView::mouseMoveEvent(QMouseEvent* event) {
    if (image_.isNull())
        return;
    if (event->buttons() & Qt::LeftButton)
        emit dragged(toImage(event->localPos()));
    else if (event->buttons() == Qt::NoButton)
        emit hovered(toImage(event->localPos()));
}

void ImageView::mouseReleaseEvent(QMouseEvent* event) {
    if (event->button() == Qt::LeftButton && !image_.isNull())
        emit released(toImage(event->localPos()));
}

}  // namespace ballplate::gui
