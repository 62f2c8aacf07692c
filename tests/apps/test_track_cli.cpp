// The estimator's command line end to end, as an installation engineer and an operator use it:
// sim -> setup -> track -> eval on a rendered door, the result JSON contract of docs/formats.md,
// the run in the store, and damaged input (missing, corrupt and wrong-size frames, a calibration
// that does not match the images, an unknown panel type) that must never lose a stored run.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/apps/cli_runner.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using pm_test::panelmark;

json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

class TrackCli : public ::testing::Test {
 protected:
  // One rendered door-clean (seed 3: no test or figure elsewhere uses it) shared by the tests.
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("pm_track_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const auto sim = panelmark("sim --scenario door-clean --seed 3 --quiet --out " + (root_ / "ds").string());
    ASSERT_EQ(sim.code, 0) << sim.err;
    const auto setup = panelmark("setup --store " + store() + " --dataset " + (root_ / "ds").string() +
                                 " --panel-type door --json " + (root_ / "setup.json").string());
    ASSERT_EQ(setup.code, 0) << setup.err;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string store() { return (root_ / "store").string(); }
  static int runCount() {
    const auto list = panelmark("db list --store " + store());
    int n = -1;
    const auto at = list.out.find("runs (");
    if (at != std::string::npos) n = std::stoi(list.out.substr(at + 6));
    return n;
  }
  static fs::path root_;
};
fs::path TrackCli::root_;

TEST_F(TrackCli, TracksTheDoorScoresItAndStoresTheRun) {
  const fs::path result = root_ / "track.json", report = root_ / "eval.json";
  const auto track = panelmark("track --store " + store() + " --panel-type door --dataset " +
                               (root_ / "ds").string() + " --json " + result.string());
  ASSERT_EQ(track.code, 0) << track.err;

  // The result contract of issue 5 / docs/formats.md.
  const json r = readJson(result);
  ASSERT_TRUE(r["detected_frame"].is_number_integer()) << r["detected_frame"];
  ASSERT_TRUE(r["frames"].is_array());
  int processed = 0, tracked = 0;  // re-initialized or tracked / tracked only
  for (const auto& f : r["frames"]) {
    for (const char* key : {"index", "t", "state", "mf_left", "mf_right", "mf_3d", "motion", "events"})
      ASSERT_TRUE(f.contains(key)) << key << " missing in frame " << f["index"];
    if (f["state"] != "tracking" && f["state"] != "reinit") continue;
    ++processed;
    tracked += f["state"] == "tracking";
    EXPECT_EQ(f["mf_left"].size(), 10u);
    EXPECT_EQ(f["mf_right"].size(), 10u);
    EXPECT_EQ(f["mf_3d"].size(), 10u);
    EXPECT_EQ(f["motion"]["R"].size(), 9u);
    EXPECT_EQ(f["motion"]["T"].size(), 3u);
    for (const auto& e : f["events"])
      for (const char* key : {"kind", "view", "mf"}) EXPECT_TRUE(e.contains(key)) << key;
  }
  // Detection fires before the last third of the travel, so most of the sequence is tracked.
  EXPECT_GE(processed, 8);

  const auto eval = panelmark("eval --dataset " + (root_ / "ds").string() + " --result " + result.string() +
                              " --json " + report.string());
  ASSERT_EQ(eval.code, 0) << eval.err;
  const json e = readJson(report);
  EXPECT_EQ(e["frames_scored"].get<int>(), processed);
  EXPECT_EQ(e["min_mf_count"].get<int>(), 10) << "an MF was lost on a clean run";
  // Regression guards at the level of the set-up's own acceptance (1.5 px RMS per view at set-up,
  // tests/engine/tracking/test_setup_sim.cpp): tracking may not add to it on a clean run. The
  // issue's tighter targets are measured by scripts/make_results.sh into docs/results.md.
  EXPECT_LE(e["mf_2d_px"]["visible"]["rmse_norm"].get<double>(), 1.5);
  // The tracker's own drift since re-initialization stays within the issue's door-clean max.
  EXPECT_LE(e["mf_2d_drift_px"]["max_norm"].get<double>(), 1.2) << "the tracker itself drifted";
  // 3D: 1.5 px of disparity error is ~30 mm of depth at 3.1 m; X and Y scale with 2.7 mm/px.
  const auto& rmse3 = e["mf_3d_m"]["rmse"];
  EXPECT_LE(rmse3[0].get<double>(), 0.004);
  EXPECT_LE(rmse3[1].get<double>(), 0.004);
  EXPECT_LE(rmse3[2].get<double>(), 0.030);

  // The run is in the store, completed, with the frame count of the dataset.
  const auto list = panelmark("db list --store " + store());
  EXPECT_NE(list.out.find("completed"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("\"tracked\":" + std::to_string(tracked)), std::string::npos) << list.out;
  const auto check = panelmark("db check --store " + store());
  EXPECT_EQ(check.code, 0) << check.out << check.err;
}

TEST_F(TrackCli, DamagedFramesAreLoggedAndSkippedAndTheRunStaysConsistent) {
  const fs::path ds = root_ / "damaged";
  fs::remove_all(ds);
  fs::copy(root_ / "ds", ds, fs::copy_options::recursive);
  const fs::path frames = ds / "frames";
  fs::remove(frames / "000012_L.png");
  {  // A truncated PNG, as an interrupted copy leaves it.
    std::ifstream in(frames / "000013_R.png", std::ios::binary);
    std::string bytes(std::istreambuf_iterator<char>(in), {});
    in.close();
    std::ofstream(frames / "000013_R.png", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 3);
  }
  {  // A frame from another camera: half the calibrated size.
    const cv::Mat img = cv::imread((frames / "000014_L.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(img.empty());
    cv::Mat half;
    cv::resize(img, half, cv::Size(img.cols / 2, img.rows / 2));
    ASSERT_TRUE(cv::imwrite((frames / "000014_L.png").string(), half));
  }
  const int before = runCount();
  const fs::path result = root_ / "damaged.json";
  const auto track = panelmark("track --store " + store() + " --panel-type door --dataset " + ds.string() +
                               " --json " + result.string());
  ASSERT_EQ(track.code, 0) << track.err;
  // Each skipped frame is named with its file and its problem.
  EXPECT_NE(track.err.find("frame 12 skipped: " + (frames / "000012_L.png").string() + ": missing"),
            std::string::npos) << track.err;
  EXPECT_NE(track.err.find("000013_R.png: not a readable image"), std::string::npos) << track.err;
  EXPECT_NE(track.err.find("000014_L.png: image is 320x240, the calibration says 640x480"), std::string::npos)
      << track.err;
  const json r = readJson(result);
  int skipped = 0;
  for (const auto& f : r["frames"]) skipped += f["state"] == "skipped";
  EXPECT_EQ(skipped, 3);
  EXPECT_EQ(runCount(), before + 1);
  EXPECT_NE(panelmark("db list --store " + store()).out.find("\"skipped\":3"), std::string::npos);
  EXPECT_EQ(panelmark("db check --store " + store()).code, 0);
}

TEST_F(TrackCli, UnknownPanelTypeAndMismatchedCalibrationAreClearErrorsAndStoreNothing) {
  const int before = runCount();
  const auto unknown = panelmark("track --store " + store() + " --panel-type hood --dataset " +
                                 (root_ / "ds").string());
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.err.find("panel type 'hood' is not in the store"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("known: door"), std::string::npos) << unknown.err;

  // The SLS rig (1392x1040) put where the SSPME's (640x480) belongs.
  const fs::path ds = root_ / "wrong_calib";
  fs::remove_all(ds);
  fs::copy(root_ / "ds", ds, fs::copy_options::recursive);
  ASSERT_EQ(panelmark("rig default --which sls --out " + (ds / "calib" / "sspme.yml").string()).code, 0);
  const auto mismatch = panelmark("track --store " + store() + " --panel-type door --dataset " + ds.string());
  EXPECT_EQ(mismatch.code, 1);
  EXPECT_NE(mismatch.err.find("disagrees with calib/sspme.yml"), std::string::npos) << mismatch.err;
  EXPECT_EQ(runCount(), before);
  EXPECT_EQ(panelmark("db check --store " + store()).code, 0);
}

}  // namespace
