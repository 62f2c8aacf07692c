#include "gui/tracking_worker.h"

namespace pm {
namespace gui {

QImage toQImage(const cv::Mat& grey) {
  if (grey.empty() || grey.type() != CV_8UC1) return {};
  QImage img(grey.data, grey.cols, grey.rows, static_cast<int>(grey.step), QImage::Format_Grayscale8);
  return img.copy();  // own the pixels: the cv::Mat dies with the worker's frame
}

void TrackingWorker::run(const QString& store, const QString& panel_type, const QString& dataset,
                         bool supervision) {
  stop_.store(false);
  station::TrackSessionRequest req{store.toStdString(), panel_type.toStdString(),
                                   dataset.toStdString(), supervision, {}};
  // The pipeline hands over the pair it decoded; toQImage copies it, so nothing is read twice.
  auto observer = [&](const TrackFrameResult& f, const FramePair& images, int count) {
    FrameView v;
    v.frame = f;
    v.frame_count = count;
    v.left = toQImage(images.left);
    v.right = toQImage(images.right);
    emit frameReady(v);
    return !stop_.load();
  };
  auto summary = station::runTrackSession(req, observer);
  if (!summary) {
    emit failed(QString::fromStdString(summary.message()));
    return;
  }
  emit finished(QString::fromStdString(summary->status), summary->run_id, summary->frames_processed);
}

}  // namespace gui
}  // namespace pm
