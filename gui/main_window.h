#pragma once
// The station window. Operator: both live camera views with MFs and supervision events, the
// station state, start/stop, alarms. Quality engineer: past runs from the store, the 3D MF
// trajectories, per-frame plots, the stored events, and each stored frame with its MFs. All work happens in engine/db controllers on a worker thread.

#include <QMainWindow>
#include <QThread>
#include <optional>
#include <vector>

#include "db/records.h"
#include "engine/dataset/dataset.h"
#include "engine/geometry/types.h"
#include "gui/tracking_worker.h"

class QComboBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QProgressBar;
class QPushButton;
class QTableWidget;
class QTabWidget;
class QCheckBox;
class QSlider;

class QLineSeries;
class QChartView;

namespace pm {
namespace gui {

class CameraView;
class CloudView;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  void setStore(const QString& dir);      // also refreshes panel types and runs
  void setDataset(const QString& dir);
  void setPanelType(const QString& name);
  bool isRunning() const { return running_; }

  // For tests and the user guide's screenshots.
  CameraView* leftView() const { return left_; }
  CameraView* rightView() const { return right_; }
  CloudView* cloudView() const { return cloud_; }
  QTableWidget* runsTable() const { return runs_; }
  QTableWidget* eventsTable() const { return events_; }
  int plottedFrames() const;  // points of the inter-frame translation plot
  QSlider* reviewSlider() const { return review_slider_; }  // frame of the run under review
  QListWidget* alarms() const { return alarms_; }
  QPushButton* startButton() const { return start_; }
  QPushButton* stopButton() const { return stop_; }
  QString stateText() const;
  int framesShown() const { return frames_shown_; }
  TrackingWorker* worker() const { return worker_; }

 public slots:
  void startTracking();
  void stopTracking();
  void refreshRuns();
  void showRun(int row);

 signals:
  void runFinished(const QString& status);
  void startRequested(const QString& store, const QString& panel_type, const QString& dataset,
                      bool supervision);

 private slots:
  void onFrame(const pm::gui::FrameView& view);
  void onFinished(const QString& status, qlonglong run_id, int frames);
  void onFailed(const QString& message);

 private:
  void buildUi();
  void refreshPanelTypes();
  void setRunning(bool running);
  void addAlarm(const QString& text);
  void resetRunViews();
  void appendEvent(qlonglong frame, const QString& kind, const QString& view, int mf,
                   const QString& detail);
  void fitPlotAxes(int frame_count);
  void showReviewFrame(int position);  // position in review_frames_

  QLineEdit* store_edit_ = nullptr;
  QLineEdit* dataset_edit_ = nullptr;
  QComboBox* panel_type_ = nullptr;
  QCheckBox* supervision_ = nullptr;
  QPushButton* start_ = nullptr;
  QPushButton* stop_ = nullptr;
  QLabel* state_ = nullptr;
  QProgressBar* progress_ = nullptr;
  CameraView* left_ = nullptr;
  CameraView* right_ = nullptr;
  CloudView* cloud_ = nullptr;
  QTableWidget* events_ = nullptr;
  QTableWidget* runs_ = nullptr;
  QListWidget* alarms_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  QLineSeries* translation_series_ = nullptr;
  QChartView* chart_view_ = nullptr;

  QThread worker_thread_;
  TrackingWorker* worker_ = nullptr;
  bool running_ = false;
  int frames_shown_ = 0;
  std::vector<Points3> trajectory_;

  // The past run under review: its stored frames and events, and its recording if still readable.
  QSlider* review_slider_ = nullptr;
  qlonglong review_run_ = -1;
  std::vector<db::FrameRecord> review_frames_;
  std::vector<db::EventRecord> review_events_;
  std::optional<Dataset> review_dataset_;
};

}  // namespace gui
}  // namespace pm
