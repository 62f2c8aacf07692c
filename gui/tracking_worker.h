#pragma once
// Runs the track controller (apps/station/track_session.h) on a worker thread so the GUI never
// blocks; every processed frame comes back to the GUI thread as a FrameView signal.

#include <QImage>
#include <QObject>
#include <QString>
#include <atomic>

#include "apps/station/track_session.h"

namespace pm {
namespace gui {

struct FrameView {
  QImage left, right;          // the frames as the cameras saw them (grey)
  TrackFrameResult frame;
  int frame_count = 0;
};

class TrackingWorker : public QObject {
  Q_OBJECT
 public:
  using QObject::QObject;
  // Thread-safe: asks the running session to stop after the current frame.
  void requestStop() { stop_.store(true); }

 public slots:
  void run(const QString& store, const QString& panel_type, const QString& dataset, bool supervision);

 signals:
  void frameReady(const pm::gui::FrameView& view);
  void finished(const QString& status, qlonglong run_id, int frames);
  void failed(const QString& message);

 private:
  std::atomic<bool> stop_{false};
};

QImage toQImage(const cv::Mat& grey);

}  // namespace gui
}  // namespace pm

Q_DECLARE_METATYPE(pm::gui::FrameView)
