// `panelmark calibrate ...` as a process: reports, result files, the store hook, and that a
// failed calibration leaves the previous active calibration active (issue 6, bad input).

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "db/store.h"
#include "engine/calib/robot_poses.h"
#include "engine/geometry/rig_file.h"

namespace pm::calib {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CliRun { int code; std::string err, out; };

// The panelmark binary next to this test (both in the build's bin/); PANELMARK_BIN overrides.
std::string binDir() {
  if (const char* b = std::getenv("PANELMARK_BIN")) return b;
  return fs::read_symlink("/proc/self/exe").parent_path().string();
}

CliRun panelmark(const std::string& args) {
  const fs::path errf = fs::temp_directory_path() / ("pm_calib_cli_err_" + std::to_string(::getpid()));
  const fs::path outf = fs::temp_directory_path() / ("pm_calib_cli_out_" + std::to_string(::getpid()));
  const std::string cmd = binDir() + "/panelmark " + args + " > " + outf.string() + " 2> " + errf.string();
  const int rc = std::system(cmd.c_str());
  auto slurp = [](const fs::path& f) {
    std::ifstream in(f);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string err = slurp(errf), out = slurp(outf);
  fs::remove(errf);
  fs::remove(outf);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, err, out};
}

json readJson(const fs::path& p) {
  std::ifstream in(p);
  json j;
  in >> j;
  return j;
}

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("pm_calib_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const std::string kData = "/usr/share/doc/opencv-doc/examples/data";

TEST(CalibrateCli, StereoOnRealDataWritesRigReportAndStoreAndFailuresKeepTheActiveOne) {
  if (!fs::exists(kData + "/left01.jpg")) GTEST_SKIP() << "opencv-doc examples not installed";
  const fs::path d = tempDir("stereo");
  const std::string store = (d / "store").string();
  auto r = panelmark("calibrate stereo --left '" + kData + "/left[0-9]*.jpg' --right '" + kData +
                     "/right[0-9]*.jpg' --board 9x6 --square 0.025 --no-reject --out " + (d / "rig.yml").string() +
                     " --json " + (d / "report.json").string() + " --store " + store + " --user installer-ann");
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = readJson(d / "report.json");
  for (const char* k : {"pairs_used", "rms_left_px", "rms_right_px", "rms_stereo_px", "epipolar_mean_px", "baseline_m", "views", "rejected"})
    EXPECT_TRUE(rep.contains(k)) << k;
  EXPECT_EQ(rep["pairs_used"].get<int>(), 13);
  EXPECT_EQ(rep["views"].size(), 13u);
  EXPECT_LT(rep["rms_stereo_px"].get<double>(), 0.634);
  EXPECT_LT(rep["epipolar_mean_px"].get<double>(), 0.445);
  auto rig = readRigFile((d / "rig.yml").string());
  ASSERT_TRUE(rig.ok()) << rig.message();
  EXPECT_NEAR(rig->baseline(), rep["baseline_m"].get<double>(), 1e-12);

  {
    auto s = db::Store::open(store, db::OpenMode::ReadOnly);
    ASSERT_TRUE(s.ok()) << s.message();
    auto active = s->activeCalibration(db::kCalibStereo);
    ASSERT_TRUE(active.ok() && active->has_value());
    EXPECT_EQ((*active)->created_by, "installer-ann");
    EXPECT_TRUE(fs::exists(s->resolve((*active)->file)));
    EXPECT_NE((*active)->metrics_json.find("rms_stereo_px"), std::string::npos);
  }
  // Bad input: patterns matching nothing, then too few pairs. Exit 1, message names the problem, nothing written,
  // the store's active stereo calibration is still the first one.
  const fs::path empty = d / "empty";
  fs::create_directories(empty);
  auto bad = panelmark("calibrate stereo --left '" + (empty / "*_L.png").string() + "' --right '" +
                       (empty / "*_R.png").string() + "' --out " + (d / "rig2.yml").string() + " --store " + store);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("no file matches"), std::string::npos) << bad.err;
  auto few = panelmark("calibrate stereo --left '" + kData + "/left0[1-3].jpg' --right '" + kData +
                       "/right0[1-3].jpg' --out " + (d / "rig3.yml").string() + " --store " + store);
  EXPECT_EQ(few.code, 1);
  EXPECT_NE(few.err.find("too few checkerboard pairs: 3"), std::string::npos) << few.err;
  EXPECT_FALSE(fs::exists(d / "rig2.yml"));
  EXPECT_FALSE(fs::exists(d / "rig3.yml"));
  auto s = db::Store::open(store, db::OpenMode::ReadOnly);
  ASSERT_TRUE(s.ok());
  auto all = s->listCalibrations();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 1u);
  auto active = s->activeCalibration(db::kCalibStereo);
  ASSERT_TRUE(active.ok() && active->has_value());
  EXPECT_EQ((*active)->created_by, "installer-ann");
  fs::remove_all(d);
}

TEST(CalibrateCli, IntrinsicsReportsViewsCoverageAndNoBoardFiles) {
  if (!fs::exists(kData + "/left01.jpg")) GTEST_SKIP() << "opencv-doc examples not installed";
  const fs::path d = tempDir("intrinsics");
  // A view without a board among the good ones: skipped and named, the calibration still runs.
  for (const char* f : {"left01.jpg", "left02.jpg", "left03.jpg", "left04.jpg", "left05.jpg", "left06.jpg"})
    fs::copy_file(kData + "/" + f, d / f);
  {
    std::ofstream junk(d / "left99.jpg");  // not an image: an error naming the file
  }
  auto unreadable = panelmark("calibrate intrinsics --images '" + (d / "left*.jpg").string() + "' --out " + (d / "cam.yml").string());
  EXPECT_EQ(unreadable.code, 1);
  EXPECT_NE(unreadable.err.find("left99.jpg"), std::string::npos) << unreadable.err;
  fs::remove(d / "left99.jpg");
  auto r = panelmark("calibrate intrinsics --images '" + (d / "left*.jpg").string() + "' --board 9x6 --out " +
                     (d / "cam.yml").string() + " --json " + (d / "rep.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = readJson(d / "rep.json");
  EXPECT_EQ(rep["views"].size(), 6u);
  EXPECT_GT(rep["coverage"]["hull_fraction"].get<double>(), 0.2);
  EXPECT_LT(rep["rms_px"].get<double>(), 0.5);
  EXPECT_TRUE(fs::exists(d / "cam.yml"));
  fs::remove_all(d);
}

TEST(CalibrateCli, RobotSessionAndAMissingPose) {
  const fs::path d = tempDir("robot");
  const std::string ds = (d / "session").string();
  const CliRun sim = panelmark("sim --scenario calib-robot --seed 2 --out " + ds);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const std::string store = (d / "store").string();
  auto r = panelmark("calibrate robot --dataset " + ds + " --out " + (d / "robot.json").string() + " --json " +
                     (d / "rep.json").string() + " --store " + store);
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = readJson(d / "rep.json");
  ASSERT_EQ(rep["methods"].size(), 4u);
  EXPECT_EQ(rep["result_method"], "arun_refined_reprojection");
  EXPECT_EQ(rep["methods"][0]["method"], "arun_amalgamated");
  EXPECT_EQ(rep["poses_used"].get<int>(), 15);
  const json out = readJson(d / "robot.json");
  const json truth = readJson(fs::path(ds) / "truth" / "robot.json");
  double dt = 0;
  for (int i = 0; i < 3; ++i)
    dt += std::pow(out["camR_to_robot_base"]["T"][i].get<double>() - truth["camR_to_robot_base"]["T"][i].get<double>(), 2);
  EXPECT_LT(std::sqrt(dt), 0.002);

  // Drop pose 7 from the pose file: a clear error naming the file and the pair.
  auto poses = readRobotPoses(ds + "/calib/tcp_poses.json");
  ASSERT_TRUE(poses.ok());
  poses->erase(7);
  const std::string short_file = (d / "poses_missing.json").string();
  ASSERT_TRUE(writeRobotPoses(*poses, short_file).ok());
  auto bad = panelmark("calibrate robot --dataset " + ds + " --poses " + short_file + " --out " +
                       (d / "robot2.json").string() + " --store " + store);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("poses_missing.json"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("no pose with index 7"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(d / "robot2.json"));
  auto s = db::Store::open(store, db::OpenMode::ReadOnly);
  ASSERT_TRUE(s.ok()) << s.message();
  auto all = s->listCalibrations();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 1u);  // the failed run added nothing
  auto active = s->activeCalibration(db::kCalibHandEye);
  ASSERT_TRUE(active.ok() && active->has_value());
  EXPECT_EQ((*active)->id, rep["store"]["calibration_id"].get<int64_t>());
  fs::remove_all(d);
}

// The SLS link of issue 6 from a rendered door-all: SLS MFs matched in its sls/ images, SSPME
// MFs from the set-up of its init/ view, Arun; then a dataset with a missing SLS image.
TEST(CalibrateCli, SlsLinkFromADatasetAndAMissingSlsImage) {
  const fs::path d = tempDir("sls");
  const std::string ds = (d / "door").string();
  const CliRun sim = panelmark("sim --scenario door-all --frames 1 --seed 2 --quiet --out " + ds);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const std::string store = (d / "store").string();
  auto r = panelmark("calibrate sls --dataset " + ds + " --out " + (d / "sls.json").string() + " --json " +
                     (d / "rep.json").string() + " --store " + store);
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = readJson(d / "rep.json");
  EXPECT_EQ(rep["method"], "arun");
  EXPECT_GE(rep["sls_pair"]["matched"].get<int>(), 8);  // see test_sls_link: 49 of 50 on seeds 1-5
  ASSERT_EQ(rep["sls_pair"]["mfs"].size(), 10u);
  EXPECT_EQ(rep["three_point"]["points_used"].size(), 3u);
  // The written Q applied to the true SLS MFs against the true CamR MFs at the init pose: the
  // link's own error. X/Y within the 3 mm acceptance, Z at the measured level of
  // test_sls_link (the SSPME's triangulation limits it; door-all seed 2: 0.13 / 0.19 / 2.58 mm).
  const json out = readJson(d / "sls.json");
  RigidTransform Q;
  for (int i = 0; i < 3; ++i) {
    Q.t(i) = out["sls_left_to_camR"]["T"][i].get<double>();
    for (int j = 0; j < 3; ++j) Q.R(i, j) = out["sls_left_to_camR"]["R"][3 * i + j].get<double>();
  }
  const json sls_truth = readJson(fs::path(ds) / "truth" / "sls.json");
  const json init_truth = readJson(fs::path(ds) / "truth" / "init.json");
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  const size_t n = sls_truth["mf_3d"].size();
  ASSERT_EQ(n, 10u);
  for (size_t k = 0; k < n; ++k) {
    Vec3 xs, xc;
    for (int i = 0; i < 3; ++i) {
      xs(i) = sls_truth["mf_3d"][k][size_t(i)].get<double>();
      xc(i) = init_truth["mf_3d"][k][size_t(i)].get<double>();
    }
    sq += (Q.apply(xs) - xc).cwiseAbs2();
  }
  const Vec3 rmse = (sq / double(n)).cwiseSqrt();
  EXPECT_LT(rmse.x(), 0.003);
  EXPECT_LT(rmse.y(), 0.003);
  EXPECT_LT(rmse.z(), 0.005);
  // The report's truth block (sls_link_accuracy.h): its link_at_mfs is the figure just computed
  // (all 10 MFs matched on this seed), its fit_residual is Table 6.1's transfer_errors, and the
  // printed line names both measures.
  ASSERT_TRUE(rep.contains("truth")) << rep.dump();
  ASSERT_EQ(rep["mfs"].get<size_t>(), n);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(rep["truth"]["arun"]["link_at_mfs"]["rmse_m"][size_t(i)].get<double>(), rmse(i), 1e-9);
    EXPECT_NEAR(rep["truth"]["arun"]["fit_residual"]["rmse_m"][size_t(i)].get<double>(),
                rep["arun"]["transfer_errors"]["rmse_m"][size_t(i)].get<double>(), 1e-12);
  }
  EXPECT_LT(rep["truth"]["arun"]["transferred"]["rmse_m"][0].get<double>(), 0.003);
  EXPECT_NE(r.out.find("fit residual (Table 6.1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vs truth: transferred MFs"), std::string::npos) << r.out;

  // A dataset whose SLS right image is missing: exit 1 naming it, nothing written, the store's
  // active SLS link unchanged.
  const fs::path bad = d / "door_bad";
  fs::copy(ds, bad, fs::copy_options::recursive);
  fs::remove(bad / "sls" / "000000_R.png");
  auto b = panelmark("calibrate sls --dataset " + bad.string() + " --out " + (d / "sls2.json").string() +
                     " --store " + store);
  EXPECT_EQ(b.code, 1);
  EXPECT_NE(b.err.find("000000_R.png"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(d / "sls2.json"));
  auto s = db::Store::open(store, db::OpenMode::ReadOnly);
  ASSERT_TRUE(s.ok()) << s.message();
  auto active = s->activeCalibration(db::kCalibSls);
  ASSERT_TRUE(active.ok() && active->has_value());
  EXPECT_EQ((*active)->id, rep["store"]["calibration_id"].get<int64_t>());
  fs::remove_all(d);
}

TEST(CalibrateCli, WandSessionReportsSkippedFrames) {
  const fs::path d = tempDir("wand");
  const std::string ds = (d / "session").string();
  const CliRun sim = panelmark("sim --scenario calib-wand --seed 4 --frames 36 --out " + ds);
  ASSERT_EQ(sim.code, 0) << sim.err;
  auto r = panelmark("calibrate wand --dataset " + ds + " --out " + (d / "rig.yml").string() + " --json " + (d / "rep.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = readJson(d / "rep.json");
  EXPECT_EQ(rep["skipped"].size(), 6u);  // 2 of every 12 frames hide an LED
  EXPECT_NE(r.err.find("one LED hidden"), std::string::npos);
  auto truth = readRigFile(ds + "/truth/rig.yml");
  ASSERT_TRUE(truth.ok());
  EXPECT_NEAR(rep["baseline_m"].get<double>(), truth->baseline(), 0.002);
  fs::remove_all(d);
}

}  // namespace
}  // namespace pm::calib
