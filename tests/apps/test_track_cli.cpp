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
  static int runCount(const std::string& store_dir = store()) {
    const auto list = panelmark("db list --store " + store_dir);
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

// The set-up measures the re-initialization offset at the set-up pose once (the start noise of
// every track run, start_noise_estimate.h), shows it and stores it in initialization.json. A
// folder written before that (no key) tracks to the same figures, measuring it in the run and
// saying so in the start_noise event; a damaged value fails the run naming the file and the key.
TEST_F(TrackCli, SetUpStoresTheStartNoiseOffsetAndAnOlderFolderTracksTheSame) {
  const json setup = readJson(root_ / "setup.json");
  ASSERT_TRUE(setup.contains("setup_reinit_offset")) << setup.dump();
  const fs::path folder = setup["init_folder"].get<std::string>();
  const json stored = readJson(folder / "initialization.json")["setup_reinit_offset"];
  EXPECT_EQ(stored, setup["setup_reinit_offset"]);
  EXPECT_EQ(stored["mfs"].get<int>(), 10);
  // The door's MFs are refined by re-initialization as by the set-up: a few hundredths of a pixel
  // (docs/estimator.md: 0.024 px on seed 1), well under the 0.38 px floor it is added to.
  EXPECT_LT(stored["view_px"].get<double>(), 0.1);

  // An older store: the same set-up without the key (stores are moved as whole folders).
  const fs::path old_store = root_ / "store_old";
  fs::remove_all(old_store);
  fs::copy(store(), old_store, fs::copy_options::recursive);
  const fs::path old_json = old_store / fs::relative(folder, store()) / "initialization.json";
  ASSERT_TRUE(fs::exists(old_json)) << old_json;
  json j = readJson(old_json);
  j.erase("setup_reinit_offset");
  std::ofstream(old_json) << j.dump(2);

  const fs::path a = root_ / "offset_stored.json", b = root_ / "offset_old.json";
  ASSERT_EQ(panelmark("track --store " + store() + " --panel-type door --dataset " + (root_ / "ds").string() +
                      " --json " + a.string()).code, 0);
  const auto old_track = panelmark("track --store " + old_store.string() + " --panel-type door --dataset " +
                                   (root_ / "ds").string() + " --json " + b.string());
  ASSERT_EQ(old_track.code, 0) << old_track.err;
  json ra = readJson(a), rb = readJson(b);
  ASSERT_EQ(ra["frames"].size(), rb["frames"].size());
  int notes = 0;
  for (size_t i = 0; i < ra["frames"].size(); ++i) {
    json& fa = ra["frames"][i];
    json& fb = rb["frames"][i];
    ASSERT_EQ(fa["events"].size(), fb["events"].size()) << "frame " << i;
    for (size_t k = 0; k < fa["events"].size(); ++k) {
      json& ea = fa["events"][k];
      json& eb = fb["events"][k];
      if (ea["kind"] != "start_noise") continue;
      ++notes;
      const std::string da = ea["detail"], db = eb["detail"];
      EXPECT_NE(da.find("(measured at set-up)"), std::string::npos) << da;
      EXPECT_NE(db.find("(measured now: the initialization folder was written before"), std::string::npos) << db;
      EXPECT_EQ(da.substr(0, da.find(" (measured")), db.substr(0, db.find(" (measured")));
      ea.erase("detail");
      eb.erase("detail");
    }
    EXPECT_EQ(fa, fb) << "frame " << i;  // every figure, bit for bit
  }
  EXPECT_EQ(notes, 1);

  // A damaged value: a clear error naming the file and the key, and no run is started.
  j["setup_reinit_offset"] = {{"view_px", "fast"}, {"disparity_px", 0.0}, {"mfs", 10}};
  std::ofstream(old_json) << j.dump(2);
  const int before = runCount(old_store.string());
  const auto damaged = panelmark("track --store " + old_store.string() + " --panel-type door --dataset " +
                                 (root_ / "ds").string());
  EXPECT_EQ(damaged.code, 1);
  EXPECT_NE(damaged.err.find(old_json.string() + ": setup_reinit_offset.view_px: expected a number >= 0"),
            std::string::npos) << damaged.err;
  EXPECT_EQ(runCount(old_store.string()), before);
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
