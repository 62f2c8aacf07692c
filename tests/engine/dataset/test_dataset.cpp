// The dataset folder contract (docs/dataset.md): what the writer stores the reader returns
// bit-exactly, and broken folders give errors naming the file and the problem.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "engine/dataset/dataset.h"
#include "engine/dataset/dataset_writer.h"
#include "engine/dataset/truth.h"
#include "engine/geometry/rig_file.h"
#include "engine/station/default_rigs.h"

namespace pm {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("pm_dataset_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string str() const { return path.string(); }
};

RigidTransform pose(double yaw, Vec3 t) {
  return {Eigen::AngleAxisd(yaw, Vec3::UnitY()).toRotationMatrix(), t};
}

// A minimal but complete dataset: 3 MFs, 2 frames, one defect.
void writeSmallDataset(const std::string& dir) {
  ASSERT_TRUE(createDatasetFolders(dir).ok());
  const StereoRig rig = defaultSspmeRig();
  ASSERT_TRUE(writeRigFile(rig, dir + "/calib/sspme.yml").ok());
  ASSERT_TRUE(writeRigFile(defaultSlsRig(), dir + "/calib/sls.yml").ok());
  ASSERT_TRUE(writeRobotCalibration(dir + "/calib/robot.json", pose(0.3, {1, 2, 3})).ok());
  StationInfo s;
  s.scenario = "unit";
  s.seed = 7;
  s.panel_type = "door";
  s.mf_count = 3;
  s.fps = 0.5;
  s.frame_count = 2;
  s.image_width = 640;
  s.image_height = 480;
  s.arrival_camera = "left";
  s.parameters = {{"conveyor.speed_cm_s", "1.5"}};
  ASSERT_TRUE(writeStationInfo(dir, s).ok());
  std::vector<FrameEntry> frames = {{0, 0, 0.0, "000000_L.png", "000000_R.png"},
                                    {1, 2, 4.0, "000001_L.png", "000001_R.png"}};  // capture 1 dropped
  ASSERT_TRUE(writeFrameList(dir, frames).ok());
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(100));
  img.at<uint8_t>(10, 20) = 7;
  for (int i = 0; i < 2; ++i)
    for (View v : {View::Left, View::Right}) {
      ASSERT_TRUE(writeImage(dir + "/frames/" + frameFileName(i, v), img).ok());
      ASSERT_TRUE(writeImage(dir + "/truth/masks/" + frameFileName(i, v), img).ok());
    }
  for (View v : {View::Left, View::Right}) {
    ASSERT_TRUE(writeImage(dir + "/init/" + frameFileName(0, v), img).ok());
    ASSERT_TRUE(writeImage(dir + "/background/" + frameFileName(0, v), img).ok());
    ASSERT_TRUE(writeImage(dir + "/sls/" + frameFileName(0, v), cv::Mat(1040, 1392, CV_8UC1, cv::Scalar(9))).ok());
  }
  const std::vector<Vec2> clicks = {{1.25, 2.5}, {300.125, 200.0}, {639.0, 479.0}};
  ASSERT_TRUE(writeClicks(dir + "/init/mf_clicks.json", {"000000_L.png", clicks}).ok());
  ASSERT_TRUE(writeClicks(dir + "/sls/mf_clicks.json", {"000000_L.png", clicks}).ok());
  Points3 dp(3, 2);
  dp << 0.1, 0.2, 0.3, 0.4, 1.5, 1.6;
  ASSERT_TRUE(writeDefects(dir + "/sls/defects.json", {{0, dp}}).ok());

  Truth t;
  Points3 mf(3, 3);
  mf << 0.1, 0.2, 0.3, -0.1, 0.0, 0.1, 3.0, 3.1, 3.2;
  t.mf_model = mf;
  t.defects_model = {dp};
  t.init.panel_pose = pose(0.01, {0, 0, 3.1});
  t.init.mf_3d = mf;
  t.init.mf_left = t.init.mf_right = clicks;
  t.init_t = 18.0;
  t.sls = t.init;
  t.robot_base_to_camR = pose(0.3, {1, 2, 3});
  t.sls_left_to_camR = pose(-0.2, {0.1, 0.2, 1.7});
  for (int i = 0; i < 2; ++i) {
    TruthFrame f;
    f.index = i;
    f.t = i * 4.0;
    f.pose = t.init;
    f.visible_left = {true, false, true};
    f.visible_right = {true, true, false};
    f.motion = pose(0.001 * i, {0.01, 0, 0});
    f.from_init = pose(0.1, {-0.2, 0, 0.05});
    f.defects_3d = {dp};
    f.repeated = i == 1;
    f.conveyor_s = 0.1 * i;
    t.frames.push_back(f);
  }
  ASSERT_TRUE(writeTruth(dir, t).ok());
}

TEST(Dataset, RoundTripsEveryField) {
  TempDir d;
  writeSmallDataset(d.str());
  auto ds = openDataset(d.str());
  ASSERT_TRUE(ds.ok()) << ds.message();
  EXPECT_EQ(ds->station.scenario, "unit");
  EXPECT_EQ(ds->station.seed, 7u);
  EXPECT_EQ(ds->station.parameters.at("conveyor.speed_cm_s"), "1.5");
  EXPECT_EQ(ds->frameCount(), 2);
  EXPECT_EQ(ds->frames[1].capture, 2);
  EXPECT_EQ(ds->frames[1].t, 4.0);
  EXPECT_EQ(ds->sspme.left.K, defaultSspmeRig().left.K);
  EXPECT_EQ(ds->sls.left.width, 1392);
  ASSERT_TRUE(ds->robot_base_to_camR.has_value());
  EXPECT_EQ(ds->robot_base_to_camR->t, Vec3(1, 2, 3));
  ASSERT_EQ(ds->init_clicks.points.size(), 3u);
  EXPECT_EQ(ds->init_clicks.points[1], Vec2(300.125, 200.0));  // exact: 17 significant digits
  ASSERT_EQ(ds->sls_defects.size(), 1u);
  EXPECT_EQ(ds->sls_defects[0].points(2, 1), 1.6);
  auto img = ds->loadFrame(1, View::Right);
  ASSERT_TRUE(img.ok()) << img.message();
  EXPECT_EQ(img->type(), CV_8UC1);
  EXPECT_EQ(img->at<uint8_t>(10, 20), 7);
  EXPECT_TRUE(ds->loadInitFrame(0, View::Left).ok());
  EXPECT_TRUE(ds->loadBackground(0, View::Right).ok());
  EXPECT_TRUE(ds->loadSlsFrame(View::Left).ok());

  auto t = openTruth(d.str());
  ASSERT_TRUE(t.ok()) << t.message();
  ASSERT_EQ(t->frames.size(), 2u);
  EXPECT_EQ(t->frames[1].visible_left, (std::vector<bool>{true, false, true}));
  EXPECT_TRUE(t->frames[1].repeated);
  EXPECT_EQ(t->frames[1].motion.R, pose(0.001, Vec3::Zero()).R);
  EXPECT_EQ(t->frames[0].from_init.t, Vec3(-0.2, 0, 0.05));
  EXPECT_EQ(t->init_t, 18.0);
  EXPECT_EQ(t->sls_left_to_camR.t, Vec3(0.1, 0.2, 1.7));
  EXPECT_EQ(t->mf_model(2, 2), 3.2);
  EXPECT_TRUE(t->loadMask(0, View::Left).ok());
}

TEST(Dataset, MissingCorruptAndWrongSizeImagesNameTheFile) {
  TempDir d;
  writeSmallDataset(d.str());
  auto ds = openDataset(d.str());
  ASSERT_TRUE(ds.ok()) << ds.message();
  fs::remove(d.path / "frames/000000_L.png");
  auto missing = ds->loadFrame(0, View::Left);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("000000_L.png: missing"), std::string::npos) << missing.message();
  { std::ofstream(d.path / "frames/000000_R.png") << "not a png"; }
  auto corrupt = ds->loadFrame(0, View::Right);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.message().find("not a readable image"), std::string::npos) << corrupt.message();
  ASSERT_TRUE(writeImage((d.path / "frames/000001_L.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(1))).ok());
  auto small = ds->loadFrame(1, View::Left);
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.message().find("320x240"), std::string::npos) << small.message();
  EXPECT_FALSE(ds->loadFrame(5, View::Left).ok());
}

TEST(Dataset, InconsistentFoldersAreRejected) {
  TempDir d;
  writeSmallDataset(d.str());
  // Two clicks where station.json promises three MFs.
  ASSERT_TRUE(writeClicks((d.path / "init/mf_clicks.json").string(), {"000000_L.png", {{1, 2}, {3, 4}}}).ok());
  auto bad = openDataset(d.str());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("mf_clicks.json: 2 clicks"), std::string::npos) << bad.message();
  // A truncated JSON file.
  { std::ofstream(d.path / "frames/frames.json") << "{\"format\": \"panelmark-frames\", "; }
  auto trunc = openDataset(d.str());
  ASSERT_FALSE(trunc.ok());
  EXPECT_NE(trunc.message().find("frames.json: not valid JSON"), std::string::npos) << trunc.message();
  EXPECT_FALSE(openDataset((d.path / "nope").string()).ok());
}

}  // namespace
}  // namespace pm
