#pragma once
// One live camera view: the grey frame with the MFs and the supervision events drawn on it.

#include <QImage>
#include <QWidget>
#include <vector>

#include "engine/tracking/events.h"

namespace pm {
namespace gui {

struct CameraOverlay {
  std::vector<Vec2> mfs;                 // image pixels, click order; NaN = lost
  std::vector<SupervisionEvent> events;  // of this view only
  QString caption;                       // e.g. "CamL — frame 12 — tracking"
};

class CameraView : public QWidget {
  Q_OBJECT
 public:
  explicit CameraView(const QString& title, QWidget* parent = nullptr);
  void setFrame(const QImage& grey, const CameraOverlay& overlay);
  void clear();
  const QImage& image() const { return image_; }
  const CameraOverlay& overlay() const { return overlay_; }
  // Widget coordinates of an image pixel (OpenCV pixel centres), for tests and hit testing.
  QPointF toWidget(const Vec2& pixel) const;
  QSize sizeHint() const override { return {640, 480}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  QRectF imageRect() const;

  QString title_;
  QImage image_;
  CameraOverlay overlay_;
};

// Colour used for an MF given the events that touched it this frame (legend in the user guide).
QColor mfColour(int mf, const std::vector<SupervisionEvent>& events);

}  // namespace gui
}  // namespace pm
