#include "gui/main_window.h"

#include <QAction>
#include <QChart>
#include <QChartView>
#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QLineSeries>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QToolBar>
#include <QValueAxis>
#include <QVBoxLayout>

#include "db/store.h"
#include "gui/camera_view.h"
#include "gui/cloud_view.h"

namespace pm {
namespace gui {
namespace {

std::vector<SupervisionEvent> eventsOf(const std::vector<SupervisionEvent>& all, View v) {
  std::vector<SupervisionEvent> out;
  for (const auto& e : all)
    if (e.view == v) out.push_back(e);
  return out;
}

QString stateLabel(const std::string& state) {
  if (state == kStateWaiting) return MainWindow::tr("Waiting for a panel");
  if (state == kStateReinit) return MainWindow::tr("Panel detected, MFs re-initialized");
  if (state == kStateTracking) return MainWindow::tr("Tracking");
  if (state == kStateSkipped) return MainWindow::tr("Frame skipped");
  return QString::fromStdString(state);
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  qRegisterMetaType<pm::gui::FrameView>();
  buildUi();
  worker_ = new TrackingWorker;
  worker_->moveToThread(&worker_thread_);
  connect(&worker_thread_, &QThread::finished, worker_, &QObject::deleteLater);
  connect(this, &MainWindow::startRequested, worker_, &TrackingWorker::run);
  connect(worker_, &TrackingWorker::frameReady, this, &MainWindow::onFrame);
  connect(worker_, &TrackingWorker::finished, this, &MainWindow::onFinished);
  connect(worker_, &TrackingWorker::failed, this, &MainWindow::onFailed);
  worker_thread_.start();
  setRunning(false);
}

MainWindow::~MainWindow() {
  worker_->requestStop();
  worker_thread_.quit();
  worker_thread_.wait();
}

void MainWindow::buildUi() {
  setWindowTitle(tr("Panelmark — tracking and marking station"));
  auto* central = new QWidget;
  auto* layout = new QVBoxLayout(central);

  auto* form = new QHBoxLayout;
  store_edit_ = new QLineEdit;
  store_edit_->setPlaceholderText(tr("station store folder"));
  dataset_edit_ = new QLineEdit;
  dataset_edit_->setPlaceholderText(tr("recording (dataset folder)"));
  panel_type_ = new QComboBox;
  panel_type_->setMinimumWidth(120);
  supervision_ = new QCheckBox(tr("Supervision"));
  supervision_->setChecked(true);
  supervision_->setToolTip(tr("Coarse and fine supervision of the tracker (thesis 5.4). "
                              "Off = plain pyramidal LK, for comparison only."));
  auto* browse_store = new QPushButton(tr("Store…"));
  auto* browse_ds = new QPushButton(tr("Recording…"));
  start_ = new QPushButton(tr("Start tracking"));
  stop_ = new QPushButton(tr("Stop"));
  form->addWidget(new QLabel(tr("Store:")));
  form->addWidget(store_edit_, 2);
  form->addWidget(browse_store);
  form->addWidget(new QLabel(tr("Panel type:")));
  form->addWidget(panel_type_);
  form->addWidget(new QLabel(tr("Recording:")));
  form->addWidget(dataset_edit_, 2);
  form->addWidget(browse_ds);
  form->addWidget(supervision_);
  form->addWidget(start_);
  form->addWidget(stop_);
  layout->addLayout(form);

  auto* views = new QSplitter(Qt::Horizontal);
  left_ = new CameraView(tr("CamL"));
  right_ = new CameraView(tr("CamR"));
  views->addWidget(left_);
  views->addWidget(right_);

  tabs_ = new QTabWidget;
  cloud_ = new CloudView;
  tabs_->addTab(cloud_, tr("3D view"));
  events_ = new QTableWidget(0, 5);
  events_->setHorizontalHeaderLabels({tr("Frame"), tr("Event"), tr("View"), tr("MF"), tr("Detail")});
  events_->horizontalHeader()->setStretchLastSection(true);
  events_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  tabs_->addTab(events_, tr("Supervision events"));
  translation_series_ = new QLineSeries;
  translation_series_->setName(tr("inter-frame translation (mm)"));
  auto* chart = new QChart;
  chart->addSeries(translation_series_);
  chart->createDefaultAxes();
  chart->setTitle(tr("Panel motion per frame"));
  chart_view_ = new QChartView(chart);
  chart_view_->setRenderHint(QPainter::Antialiasing);
  tabs_->addTab(chart_view_, tr("Plots"));
  runs_ = new QTableWidget(0, 6);
  runs_->setHorizontalHeaderLabels(
      {tr("Run"), tr("Panel type"), tr("Started"), tr("Status"), tr("Recording"), tr("Summary")});
  runs_->horizontalHeader()->setStretchLastSection(true);
  runs_->setSelectionBehavior(QAbstractItemView::SelectRows);
  runs_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  tabs_->addTab(runs_, tr("Past runs"));
  alarms_ = new QListWidget;
  tabs_->addTab(alarms_, tr("Alarms"));

  // Review: step through the stored frames of a past run (enabled once a run is opened).
  auto* review = new QWidget;
  auto* review_row = new QHBoxLayout(review);
  review_row->setContentsMargins(0, 0, 0, 0);
  review_slider_ = new QSlider(Qt::Horizontal);
  review_slider_->setEnabled(false);
  review_slider_->setToolTip(tr("Frame of the past run under review (double-click a run in Past runs)"));
  review_row->addWidget(new QLabel(tr("Review frame:")));
  review_row->addWidget(review_slider_, 1);
  connect(review_slider_, &QSlider::valueChanged, this, &MainWindow::showReviewFrame);
  auto* top = new QWidget;
  auto* top_layout = new QVBoxLayout(top);
  top_layout->setContentsMargins(0, 0, 0, 0);
  top_layout->addWidget(views, 1);
  top_layout->addWidget(review);

  auto* split = new QSplitter(Qt::Vertical);
  split->addWidget(top);
  split->addWidget(tabs_);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 2);
  layout->addWidget(split, 1);
  setCentralWidget(central);

  state_ = new QLabel;
  progress_ = new QProgressBar;
  progress_->setMaximumWidth(240);
  statusBar()->addWidget(state_, 1);
  statusBar()->addPermanentWidget(progress_);

  auto* file = menuBar()->addMenu(tr("&File"));
  file->addAction(tr("Open &store…"), this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Station store"), store_edit_->text());
    if (!d.isEmpty()) setStore(d);
  });
  file->addAction(tr("Open &recording…"), this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Recording"), dataset_edit_->text());
    if (!d.isEmpty()) setDataset(d);
  });
  file->addSeparator();
  file->addAction(tr("&Quit"), this, &QWidget::close);
  connect(browse_store, &QPushButton::clicked, this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Station store"), store_edit_->text());
    if (!d.isEmpty()) setStore(d);
  });
  connect(browse_ds, &QPushButton::clicked, this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Recording"), dataset_edit_->text());
    if (!d.isEmpty()) setDataset(d);
  });
  connect(store_edit_, &QLineEdit::editingFinished, this, [this] { setStore(store_edit_->text()); });
  connect(start_, &QPushButton::clicked, this, &MainWindow::startTracking);
  connect(stop_, &QPushButton::clicked, this, &MainWindow::stopTracking);
  connect(runs_, &QTableWidget::cellDoubleClicked, this, [this](int row, int) { showRun(row); });
  resize(1400, 950);
}

QString MainWindow::stateText() const { return state_->text(); }

int MainWindow::plottedFrames() const { return int(translation_series_->count()); }

void MainWindow::setStore(const QString& dir) {
  store_edit_->setText(dir);
  refreshPanelTypes();
  refreshRuns();
}

void MainWindow::setDataset(const QString& dir) { dataset_edit_->setText(dir); }

void MainWindow::setPanelType(const QString& name) {
  const int i = panel_type_->findText(name);
  if (i >= 0) panel_type_->setCurrentIndex(i);
}

void MainWindow::refreshPanelTypes() {
  panel_type_->clear();
  auto store = db::Store::open(store_edit_->text().toStdString(), db::OpenMode::ReadOnly);
  if (!store) {
    addAlarm(QString::fromStdString(store.message()));
    return;
  }
  if (auto types = store->listPanelTypes(); types)
    for (const auto& p : *types) panel_type_->addItem(QString::fromStdString(p.name));
}

void MainWindow::refreshRuns() {
  runs_->setRowCount(0);
  auto store = db::Store::open(store_edit_->text().toStdString(), db::OpenMode::ReadOnly);
  if (!store) return;
  auto runs = store->listRuns();
  if (!runs) {
    addAlarm(QString::fromStdString(runs.message()));
    return;
  }
  for (const auto& r : *runs) {
    const int row = runs_->rowCount();
    runs_->insertRow(row);
    QString panel;
    if (auto p = store->panelType(r.panel_type_id); p) panel = QString::fromStdString(p->name);
    const QStringList cells{QString::number(r.id), panel, QString::fromStdString(r.started_at),
                            QString::fromStdString(r.status), QString::fromStdString(r.source_dataset),
                            QString::fromStdString(r.summary_json)};
    for (int c = 0; c < cells.size(); ++c) runs_->setItem(row, c, new QTableWidgetItem(cells[c]));
  }
}

void MainWindow::showRun(int row) {
  // Quality review: the stored frames of a past run, drawn in the 3D view and the plot.
  if (row < 0 || row >= runs_->rowCount() || running_) return;
  const qlonglong id = runs_->item(row, 0)->text().toLongLong();
  auto store = db::Store::open(store_edit_->text().toStdString(), db::OpenMode::ReadOnly);
  if (!store) return addAlarm(QString::fromStdString(store.message()));
  auto frames = store->frames(id);
  if (!frames) return addAlarm(QString::fromStdString(frames.message()));
  auto events = store->events(id);
  if (!events) return addAlarm(QString::fromStdString(events.message()));
  resetRunViews();
  for (const auto& f : *frames) {
    if (f.mf_3d.empty()) continue;
    trajectory_.push_back(Eigen::Map<const Points3>(f.mf_3d.data(), 3, long(f.mf_3d.size() / 3)));
    const double mm = 1e3 * Vec3(f.motion[9], f.motion[10], f.motion[11]).norm();
    translation_series_->append(double(f.index), mm);
  }
  cloud_->setTrajectory(trajectory_);
  fitPlotAxes(int(frames->size()));
  // The supervision decisions as they were stored (thesis chapter 5): why each MF moved.
  for (const auto& e : *events) {
    QString view = QString::fromStdString(e.view);  // "3D" or empty stay as stored
    if (e.view == "L") view = viewName(View::Left);
    if (e.view == "R") view = viewName(View::Right);
    appendEvent(e.frame_index.value_or(-1), QString::fromStdString(e.kind), view,
                e.mf ? int(*e.mf) : -1, QString::fromStdString(e.detail));
  }
  tabs_->setCurrentWidget(cloud_);

  // The camera views step through the stored frames; the images come from the run's recording
  // when it is still readable (a live run's images are not kept), else the MFs are drawn alone.
  review_run_ = id;
  review_frames_ = std::move(*frames);
  review_events_ = std::move(*events);
  review_dataset_.reset();
  const QString recording = runs_->item(row, 4)->text();
  if (auto ds = openDataset(recording.toStdString()); ds)
    review_dataset_ = std::move(*ds);
  else
    addAlarm(tr("Run %1: its recording cannot be read, the review shows the stored MFs without "
                "images: %2").arg(id).arg(QString::fromStdString(ds.message())));
  state_->setText(tr("Run %1: %2 frames").arg(id).arg(review_frames_.size()));
  const QSignalBlocker block(review_slider_);
  review_slider_->setRange(0, std::max(0, int(review_frames_.size()) - 1));
  review_slider_->setValue(review_slider_->maximum());
  review_slider_->setEnabled(!review_frames_.empty());
  if (!review_frames_.empty()) showReviewFrame(review_slider_->value());
}

void MainWindow::showReviewFrame(int position) {
  if (position < 0 || position >= int(review_frames_.size())) return;
  const db::FrameRecord& f = review_frames_[size_t(position)];
  auto points = [](const std::vector<double>& xy) {
    std::vector<Vec2> out;
    for (size_t i = 0; i + 1 < xy.size(); i += 2) out.emplace_back(xy[i], xy[i + 1]);
    return out;
  };
  std::vector<SupervisionEvent> left_events, right_events;
  for (const auto& e : review_events_) {
    if (e.frame_index != f.index || (e.view != "L" && e.view != "R")) continue;
    const SupervisionEvent ev{e.kind, e.view == "L" ? View::Left : View::Right, e.mf ? int(*e.mf) : -1,
                              e.detail};
    (e.view == "L" ? left_events : right_events).push_back(ev);
  }
  auto image = [&](View v) {
    if (!review_dataset_ || f.index >= review_dataset_->frameCount()) return QImage();
    auto m = review_dataset_->loadFrame(int(f.index), v);
    return m ? toQImage(*m) : QImage();
  };
  const QString state = stateLabel(f.state);
  QImage left = image(View::Left), right = image(View::Right);
  // Without the recording's image the MFs are drawn on a blank frame of the stored size.
  auto blankIfMissing = [&](QImage& img) {
    if (!img.isNull()) return;
    const int w = review_dataset_ ? review_dataset_->sspme.right.width : 640;
    const int h = review_dataset_ ? review_dataset_->sspme.right.height : 480;
    img = QImage(w, h, QImage::Format_Grayscale8);
    img.fill(40);
  };
  blankIfMissing(left);
  blankIfMissing(right);
  left_->setFrame(left, {points(f.mf_left), left_events,
                         tr("CamL — run %1 — frame %2 — %3").arg(review_run_).arg(f.index).arg(state)});
  right_->setFrame(right, {points(f.mf_right), right_events,
                           tr("CamR — run %1 — frame %2 — %3").arg(review_run_).arg(f.index).arg(state)});
}

void MainWindow::resetRunViews() {
  trajectory_.clear();
  translation_series_->clear();
  events_->setRowCount(0);
  frames_shown_ = 0;
}

void MainWindow::startTracking() {
  if (running_) return;
  if (panel_type_->currentText().isEmpty())
    return addAlarm(tr("No panel type selected: open a store that has one (panelmark setup)."));
  if (dataset_edit_->text().isEmpty()) return addAlarm(tr("No recording selected."));
  resetRunViews();
  left_->clear();
  right_->clear();
  review_slider_->setEnabled(false);
  review_frames_.clear();
  review_events_.clear();
  review_dataset_.reset();
  setRunning(true);
  state_->setText(tr("Starting…"));
  emit startRequested(store_edit_->text(), panel_type_->currentText(), dataset_edit_->text(),
                      supervision_->isChecked());
}

void MainWindow::stopTracking() {
  if (!running_) return;
  worker_->requestStop();
  state_->setText(tr("Stopping after the current frame…"));
}

void MainWindow::setRunning(bool running) {
  running_ = running;
  start_->setEnabled(!running);
  stop_->setEnabled(running);
  panel_type_->setEnabled(!running);
  store_edit_->setEnabled(!running);
  dataset_edit_->setEnabled(!running);
  supervision_->setEnabled(!running);
}

void MainWindow::addAlarm(const QString& text) {
  alarms_->addItem(QDateTime::currentDateTime().toString("hh:mm:ss  ") + text);
  alarms_->scrollToBottom();
  statusBar()->showMessage(text, 8000);
}

void MainWindow::onFrame(const FrameView& v) {
  const auto& f = v.frame;
  ++frames_shown_;
  const QString state = stateLabel(f.state);
  left_->setFrame(v.left, {f.mf_left, eventsOf(f.events, View::Left),
                           tr("CamL — frame %1 — %2").arg(f.index).arg(state)});
  right_->setFrame(v.right, {f.mf_right, eventsOf(f.events, View::Right),
                             tr("CamR — frame %1 — %2").arg(f.index).arg(state)});
  state_->setText(tr("Frame %1 of %2: %3").arg(f.index + 1).arg(v.frame_count).arg(state));
  progress_->setRange(0, v.frame_count);
  progress_->setValue(f.index + 1);
  if (f.state == kStateSkipped) addAlarm(tr("Frame %1 skipped: %2").arg(f.index).arg(QString::fromStdString(f.note)));
  for (const auto& e : f.events)
    appendEvent(f.index, QString::fromStdString(e.kind), viewName(e.view), e.mf,
                QString::fromStdString(e.detail));
  if (f.mf_3d.cols() > 0) {
    trajectory_.push_back(f.mf_3d);
    cloud_->setTrajectory(trajectory_);
    if (f.motion_valid) {
      translation_series_->append(f.index, f.motion.t.norm() * 1e3);
      fitPlotAxes(v.frame_count);
    }
  }
}

void MainWindow::appendEvent(qlonglong frame, const QString& kind, const QString& view, int mf,
                             const QString& detail) {
  const int row = events_->rowCount();
  events_->insertRow(row);
  events_->setItem(row, 0, new QTableWidgetItem(frame >= 0 ? QString::number(frame) : QString()));
  events_->setItem(row, 1, new QTableWidgetItem(kind));
  events_->setItem(row, 2, new QTableWidgetItem(view));
  events_->setItem(row, 3, new QTableWidgetItem(mf >= 0 ? QString::number(mf) : QString()));
  events_->setItem(row, 4, new QTableWidgetItem(detail));
}

void MainWindow::fitPlotAxes(int frame_count) {
  auto axes = chart_view_->chart()->axes();
  if (axes.size() < 2) return;
  axes[0]->setRange(0, std::max(1, frame_count));
  qreal ymax = 1.0;
  for (const auto& p : translation_series_->points()) ymax = std::max(ymax, p.y() * 1.2);
  axes[1]->setRange(0, ymax);
}

void MainWindow::onFinished(const QString& status, qlonglong run_id, int frames) {
  setRunning(false);
  state_->setText(tr("Run %1 %2: %3 frames processed and stored").arg(run_id).arg(status).arg(frames));
  refreshRuns();
  emit runFinished(status);
}

void MainWindow::onFailed(const QString& message) {
  setRunning(false);
  state_->setText(tr("Run failed"));
  addAlarm(message);
  refreshRuns();
  emit runFinished(QStringLiteral("failed"));
}

}  // namespace gui
}  // namespace pm
