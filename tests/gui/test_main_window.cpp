// The station window as an operator uses it, under Xvfb: real widgets, a real store, a real
// simulated recording, the real tracker on the worker thread.

#include <QApplication>
#include <QImage>
#include <QListWidget>
#include <QPushButton>
#include <QSemaphore>
#include <QSignalSpy>
#include <QSlider>
#include <QTabWidget>
#include <QTableWidget>
#include <QTest>
#include <QTranslator>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "db/store.h"
#include "engine/dataset/dataset.h"
#include "gui/camera_view.h"
#include "gui/cloud_view.h"
#include "gui/main_window.h"
#include "gui/vtk/vtk_view_widget.h"

namespace {

namespace fs = std::filesystem;

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

// One recording and one store shared by the tests (rendering and set-up take a while).
class Station : public ::testing::Environment {
 public:
  void SetUp() override {
    root = fs::temp_directory_path() / ("pm_gui_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    const std::string bin = std::string(std::getenv("PANELMARK_BIN")) + "/panelmark";
    dataset = (root / "door").string();
    store = (root / "store").string();
    ready = sh(bin + " sim --scenario door-clean --frames 13 --seed 3 --out " + dataset) == 0 &&
            sh(bin + " db init --store " + store) == 0 &&
            sh(bin + " setup --store " + store + " --dataset " + dataset + " --panel-type door") == 0;
  }
  void TearDown() override { fs::remove_all(root); }
  fs::path root;
  std::string dataset, store;
  bool ready = false;
};
Station* station = nullptr;

std::unique_ptr<pm::gui::MainWindow> openWindow() {
  auto w = std::make_unique<pm::gui::MainWindow>();
  w->setStore(QString::fromStdString(station->store));
  w->setDataset(QString::fromStdString(station->dataset));
  w->setPanelType("door");
  w->show();
  EXPECT_TRUE(QTest::qWaitForWindowExposed(w.get()));
  return w;
}

// Fraction of pixels that differ from the top-left pixel (the background).
double nonBackgroundFraction(const QImage& img) {
  const QRgb bg = img.pixel(0, 0);
  long n = 0;
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width(); x += 2) n += img.pixel(x, y) != bg;
  return double(n) / ((img.width() / 2) * (img.height() / 2));
}

TEST(MainWindow, TracksARecordingAndStoresTheRun) {
  ASSERT_TRUE(station->ready) << "could not render the recording or set up the panel type";
  auto ds = pm::openDataset(station->dataset);
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto w = openWindow();
  QSignalSpy done(w.get(), &pm::gui::MainWindow::runFinished);
  QTest::mouseClick(w->startButton(), Qt::LeftButton);
  EXPECT_TRUE(w->isRunning());
  EXPECT_FALSE(w->startButton()->isEnabled());
  EXPECT_TRUE(w->stopButton()->isEnabled());
  ASSERT_TRUE(done.wait(240000)) << "the run did not finish";
  EXPECT_EQ(done.first().first().toString(), "completed");
  EXPECT_FALSE(w->isRunning());
  EXPECT_TRUE(w->startButton()->isEnabled());

  // Every frame reached the GUI; the last one shows both images with all MFs drawn.
  EXPECT_EQ(w->framesShown(), ds->frameCount());
  const auto& left = w->leftView()->overlay();
  EXPECT_FALSE(w->leftView()->image().isNull());
  EXPECT_FALSE(w->rightView()->image().isNull());
  EXPECT_EQ(int(left.mfs.size()), ds->station.mf_count);
  EXPECT_EQ(int(w->rightView()->overlay().mfs.size()), ds->station.mf_count);
  // The MF markers are painted where the MFs are: the pixel under marker 0's ring is not the
  // camera image's grey.
  const QImage shot = w->leftView()->grab().toImage();
  ASSERT_TRUE(left.mfs[0].allFinite());
  const QPointF c = w->leftView()->toWidget(left.mfs[0]);
  bool coloured = false;
  for (int dx = -9; dx <= 9 && !coloured; ++dx)
    for (int dy = -9; dy <= 9 && !coloured; ++dy) {
      const QColor px = shot.pixelColor(int(c.x()) + dx, int(c.y()) + dy);
      // The camera image is grey; a marker is saturated colour (green, yellow, cyan).
      coloured = std::max({px.red(), px.green(), px.blue()}) -
                     std::min({px.red(), px.green(), px.blue()}) > 80;
    }
  EXPECT_TRUE(coloured);

  // The 3D view shows the current cloud and draws something besides the background.
  EXPECT_EQ(w->cloudView()->pointCount(), ds->station.mf_count);
  const QImage gl = w->cloudView()->grabFramebuffer();
  EXPECT_GT(nonBackgroundFraction(gl), 0.001);
  EXPECT_EQ(qAlpha(gl.pixel(gl.width() / 2, gl.height() / 2)), 255);  // alpha forced to 1

  // The run is in the store and in the past-runs table.
  auto store = pm::db::Store::open(station->store, pm::db::OpenMode::ReadOnly);
  ASSERT_TRUE(store.ok()) << store.message();
  auto runs = store->listRuns();
  ASSERT_TRUE(runs.ok());
  ASSERT_GE(runs->size(), 1u);
  EXPECT_EQ(runs->front().status, "completed");
  EXPECT_EQ(*store->frameCount(runs->front().id), ds->frameCount());
  EXPECT_GE(w->runsTable()->rowCount(), 1);
  EXPECT_EQ(w->runsTable()->item(0, 3)->text(), "completed");

  if (const char* dir = std::getenv("PANELMARK_SCREENSHOT_DIR"))
    w->grab().save(QString(dir) + "/gui_station.png");
}

TEST(MainWindow, StopKeepsWhatWasProcessed) {
  ASSERT_TRUE(station->ready);
  auto w = openWindow();
  QSignalSpy done(w.get(), &pm::gui::MainWindow::runFinished);
  // The operator clicks Stop while the first frame is on screen. A replay runs faster than a
  // click, so the worker is held after its first frame until the click has been made (on the
  // worker's thread, before the session asks whether to go on).
  QSemaphore clicked;
  bool held = false;
  QObject::connect(
      w->worker(), &pm::gui::TrackingWorker::frameReady, w->worker(),
      [&](const pm::gui::FrameView&) {
        if (held) return;
        held = true;
        clicked.acquire();
      },
      Qt::DirectConnection);
  w->startTracking();
  QTRY_VERIFY_WITH_TIMEOUT(w->framesShown() >= 1, 120000);
  QTest::mouseClick(w->stopButton(), Qt::LeftButton);
  clicked.release();
  ASSERT_TRUE(done.wait(120000));
  EXPECT_EQ(done.first().first().toString(), "aborted")
      << (w->alarms()->count() ? w->alarms()->item(w->alarms()->count() - 1)->text().toStdString() : "");
  auto store = pm::db::Store::open(station->store, pm::db::OpenMode::ReadOnly);
  ASSERT_TRUE(store.ok());
  auto runs = store->listRuns();
  ASSERT_TRUE(runs.ok());
  EXPECT_EQ(runs->front().status, "aborted");
  const auto n = *store->frameCount(runs->front().id);
  EXPECT_GE(n, 1);
  EXPECT_EQ(n, 1);                 // the session stopped after the frame on screen
  EXPECT_EQ(n, w->framesShown());  // every frame the operator saw was stored
  auto ds = pm::openDataset(station->dataset);
  EXPECT_LT(n, ds->frameCount());
}

TEST(MainWindow, ReviewsAPastRunIn3D) {
  ASSERT_TRUE(station->ready);
  auto w = openWindow();
  ASSERT_GE(w->runsTable()->rowCount(), 1);
  // The completed run of the first test is the oldest row.
  const int row = w->runsTable()->rowCount() - 1;
  ASSERT_EQ(w->runsTable()->item(row, 3)->text(), "completed");
  w->showRun(row);
  auto ds = pm::openDataset(station->dataset);
  EXPECT_EQ(w->cloudView()->pointCount(), ds->station.mf_count);

  // The review shows what the store holds for that run: every stored event (the detection and
  // re-initialization at least) with its frame, and one plot point per frame with a 3D cloud.
  const qlonglong id = w->runsTable()->item(row, 0)->text().toLongLong();
  auto store = pm::db::Store::open(station->store, pm::db::OpenMode::ReadOnly);
  ASSERT_TRUE(store.ok()) << store.message();
  auto events = store->events(id);
  auto frames = store->frames(id);
  ASSERT_TRUE(events.ok() && frames.ok());
  ASSERT_GE(events->size(), 1u);
  ASSERT_EQ(w->eventsTable()->rowCount(), int(events->size()));
  for (int i = 0; i < int(events->size()); ++i) {
    const auto& e = (*events)[size_t(i)];
    EXPECT_EQ(w->eventsTable()->item(i, 1)->text().toStdString(), e.kind);
    if (e.frame_index) {
      EXPECT_EQ(w->eventsTable()->item(i, 0)->text().toLongLong(), *e.frame_index);
    }
    EXPECT_EQ(w->eventsTable()->item(i, 4)->text().toStdString(), e.detail);
  }
  const auto with_cloud = std::count_if(frames->begin(), frames->end(),
                                        [](const pm::db::FrameRecord& f) { return !f.mf_3d.empty(); });
  EXPECT_EQ(w->plottedFrames(), int(with_cloud));
  EXPECT_GE(with_cloud, 1);

  // The camera views step through the stored frames: the recording's images with the MFs as
  // they were stored for that frame (the last frame first).
  ASSERT_TRUE(w->reviewSlider()->isEnabled());
  ASSERT_EQ(w->reviewSlider()->maximum(), int(frames->size()) - 1);
  EXPECT_EQ(w->reviewSlider()->value(), w->reviewSlider()->maximum());
  auto expectShown = [&](const pm::db::FrameRecord& f, bool with_image) {
    const auto& mfs = w->leftView()->overlay().mfs;
    ASSERT_EQ(2 * mfs.size(), f.mf_left.size());
    for (size_t i = 0; i < mfs.size(); ++i) {
      EXPECT_DOUBLE_EQ(mfs[i].x(), f.mf_left[2 * i]);
      EXPECT_DOUBLE_EQ(mfs[i].y(), f.mf_left[2 * i + 1]);
    }
    EXPECT_EQ(2 * w->rightView()->overlay().mfs.size(), f.mf_right.size());
    EXPECT_TRUE(w->leftView()->overlay().caption.contains(QString::number(f.index)));
    if (with_image) {
      auto img = ds->loadFrame(int(f.index), pm::View::Left);
      ASSERT_TRUE(img.ok());
      const QImage& shown = w->leftView()->image();
      ASSERT_EQ(shown.width(), img->cols);
      for (int y = 0; y < img->rows; y += 37)
        for (int x = 0; x < img->cols; x += 41) EXPECT_EQ(qGray(shown.pixel(x, y)), img->at<uint8_t>(y, x));
    }
  };
  expectShown(frames->back(), true);
  const auto first_tracked = std::find_if(frames->begin(), frames->end(),
                                          [](const pm::db::FrameRecord& f) { return !f.mf_left.empty(); });
  ASSERT_NE(first_tracked, frames->end());
  w->reviewSlider()->setValue(int(first_tracked - frames->begin()));
  expectShown(*first_tracked, true);

  if (const char* dir = std::getenv("PANELMARK_SCREENSHOT_DIR")) {
    w->reviewSlider()->setValue(w->reviewSlider()->maximum());
    w->grab().save(QString(dir) + "/gui_review_3d.png");
    auto* tabs = w->findChild<QTabWidget*>();
    ASSERT_NE(tabs, nullptr);
    tabs->setCurrentWidget(w->eventsTable());
    // Show the supervision decisions rather than the detection log of the waiting frames.
    for (int i = 0; i < w->eventsTable()->rowCount(); ++i)
      if (!w->eventsTable()->item(i, 1)->text().startsWith("detection")) {
        w->eventsTable()->scrollToItem(w->eventsTable()->item(i, 0), QAbstractItemView::PositionAtTop);
        break;
      }
    QTest::qWait(50);
    w->grab().save(QString(dir) + "/gui_review_events.png");
  }

  // A run whose recording has gone (moved, archived) is still reviewed from the store: an alarm
  // names the recording, the stored MFs are drawn without images.
  const fs::path moved = station->root / "door-moved";
  fs::rename(station->dataset, moved);
  const int alarms_before = w->alarms()->count();
  w->showRun(row);
  fs::rename(moved, station->dataset);
  ASSERT_GT(w->alarms()->count(), alarms_before);
  EXPECT_TRUE(w->alarms()->item(w->alarms()->count() - 1)->text().contains(
      QString::fromStdString(station->dataset)));
  expectShown(frames->back(), false);
  EXPECT_EQ(w->eventsTable()->rowCount(), int(events->size()));
}

TEST(MainWindow, ErrorsReachTheAlarmListWithoutBlocking) {
  ASSERT_TRUE(station->ready);
  auto w = openWindow();
  w->setDataset(QString::fromStdString((station->root / "no-such-recording").string()));
  QSignalSpy done(w.get(), &pm::gui::MainWindow::runFinished);
  w->startTracking();
  ASSERT_TRUE(done.wait(30000));
  EXPECT_EQ(done.first().first().toString(), "failed");
  ASSERT_GE(w->alarms()->count(), 1);
  EXPECT_TRUE(w->alarms()->item(w->alarms()->count() - 1)->text().contains("no-such-recording"));
  EXPECT_TRUE(w->startButton()->isEnabled());
}

TEST(MainWindow, SpeaksFrenchAndGerman) {
  QTranslator fr, de;
  ASSERT_TRUE(fr.load(":/i18n/panelmark_fr"));
  ASSERT_TRUE(de.load(":/i18n/panelmark_de"));
  QApplication::installTranslator(&fr);
  {
    pm::gui::MainWindow w;
    EXPECT_EQ(w.startButton()->text(), QString::fromUtf8("Démarrer le suivi"));
  }
  QApplication::removeTranslator(&fr);
  QApplication::installTranslator(&de);
  {
    pm::gui::MainWindow w;
    EXPECT_EQ(w.startButton()->text(), QString::fromUtf8("Verfolgung starten"));
  }
  QApplication::removeTranslator(&de);
  pm::gui::MainWindow w;
  EXPECT_EQ(w.startButton()->text(), "Start tracking");
}

}  // namespace

int main(int argc, char** argv) {
  pm::gui::VtkViewWidget::setDefaultSurfaceFormat();
  QApplication app(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  station = new Station;
  ::testing::AddGlobalTestEnvironment(station);
  return RUN_ALL_TESTS();
}
