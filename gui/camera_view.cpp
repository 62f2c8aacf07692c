#include "gui/camera_view.h"

#include <QPainter>
#include <cmath>

namespace pm {
namespace gui {

CameraView::CameraView(const QString& title, QWidget* parent) : QWidget(parent), title_(title) {
  setMinimumSize(320, 240);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  setAttribute(Qt::WA_OpaquePaintEvent);
}

void CameraView::setFrame(const QImage& grey, const CameraOverlay& overlay) {
  image_ = grey;
  overlay_ = overlay;
  update();
}

void CameraView::clear() {
  image_ = QImage();
  overlay_ = {};
  update();
}

QRectF CameraView::imageRect() const {
  if (image_.isNull()) return rect();
  const QSizeF s = QSizeF(image_.size()).scaled(size(), Qt::KeepAspectRatio);
  return {QPointF((width() - s.width()) / 2.0, (height() - s.height()) / 2.0), s};
}

QPointF CameraView::toWidget(const Vec2& p) const {
  const QRectF r = imageRect();
  const double sx = r.width() / std::max(1, image_.width());
  const double sy = r.height() / std::max(1, image_.height());
  // OpenCV pixel centres: pixel (0, 0) covers [-0.5, 0.5).
  return {r.left() + (p.x() + 0.5) * sx, r.top() + (p.y() + 0.5) * sy};
}

QColor mfColour(int mf, const std::vector<SupervisionEvent>& events) {
  QColor c(60, 220, 60);  // tracked by LK, accepted
  for (const auto& e : events) {
    if (e.mf != mf) continue;
    if (e.kind.find("replenish") != std::string::npos) c = QColor(255, 255, 255);
    else if (e.kind.find("correct") != std::string::npos || e.kind.find("reproject") != std::string::npos)
      c = QColor(255, 200, 0);
    else if (e.kind.find("vnc") != std::string::npos) c = QColor(0, 200, 255);
  }
  return c;
}

void CameraView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(30, 30, 34));
  p.setRenderHint(QPainter::Antialiasing);
  if (image_.isNull()) {
    p.setPen(QColor(160, 160, 160));
    p.drawText(rect(), Qt::AlignCenter, title_ + "\n" + tr("no frame"));
    return;
  }
  p.drawImage(imageRect(), image_);
  const double scale = imageRect().width() / std::max(1, image_.width());
  const double radius = std::max(4.0, 6.0 * scale);
  QFont f = p.font();
  f.setPointSizeF(std::max(7.0, 8.0 * scale));
  p.setFont(f);
  for (int i = 0; i < static_cast<int>(overlay_.mfs.size()); ++i) {
    const Vec2& m = overlay_.mfs[i];
    if (!m.allFinite()) continue;
    const QPointF c = toWidget(m);
    p.setPen(QPen(mfColour(i, overlay_.events), 1.6));
    p.setBrush(Qt::NoBrush);
    p.drawEllipse(c, radius, radius);
    p.drawLine(c - QPointF(radius * 0.5, 0), c + QPointF(radius * 0.5, 0));
    p.drawLine(c - QPointF(0, radius * 0.5), c + QPointF(0, radius * 0.5));
    p.drawText(c + QPointF(radius + 2, -radius), QString::number(i));
  }
  // Caption bar: which camera, which frame, what state.
  const QString caption = overlay_.caption.isEmpty() ? title_ : overlay_.caption;
  const QRectF bar(0, 0, width(), p.fontMetrics().height() + 6);
  p.fillRect(bar, QColor(0, 0, 0, 150));
  p.setPen(Qt::white);
  p.drawText(bar.adjusted(6, 0, -6, 0), Qt::AlignVCenter | Qt::AlignLeft, caption);
}

}  // namespace gui
}  // namespace pm
