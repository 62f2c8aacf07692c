// panelmark calibrate intrinsics|stereo|wand|robot|sls: the calibration controllers
// (engine/calib) from the command line. Every run writes its result file atomically, a JSON
// report (--json), and, with --store DIR, records the calibration (metrics + who made it) as
// the active one of its kind. A failed run writes nothing and leaves the store untouched, so
// the previous active calibration stays active. docs/calibration.md describes every report.

#include <glob.h>

#include <array>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <utility>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "db/store.h"
#include "engine/calib/calibration_session.h"
#include "engine/calib/intrinsics_file.h"
#include "engine/calib/robot_calibration.h"
#include "engine/calib/sls_link.h"
#include "engine/calib/sls_link_accuracy.h"
#include "engine/calib/sls_link_session.h"
#include "engine/calib/stereo_calibration.h"
#include "engine/calib/wand_calibration.h"
#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/geometry/rig_file.h"
#include "engine/tracking/setup_controller.h"

namespace pm::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace pm::calib;

const std::string kPath = "panelmark calibrate";

// --- inputs ------------------------------------------------------------------------------

Expected<std::vector<std::string>> expandGlob(const std::string& pattern, const std::string& option) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);  // sorted by glob(3)
  std::vector<std::string> out;
  if (rc == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  if (out.empty()) return makeError("--" + option + " '" + pattern + "': no file matches");
  return out;
}

Expected<BoardSpec> boardFrom(const Args& a) {
  auto sq = a.number("square");
  if (!sq) return sq.error();
  return parseBoardSpec(a.get("board"), *sq);
}

struct Pairs {
  std::vector<std::string> left, right;
  std::vector<int> indices;
  std::optional<CalibrationSession> session;
};

Expected<Pairs> pairsFrom(const Args& a, const std::string& expected_session) {
  Pairs p;
  if (a.has("dataset")) {
    auto s = readCalibrationSession(a.get("dataset"));
    if (!s) return s.error();
    if (s->name != expected_session)
      return makeError("--dataset " + a.get("dataset") + ": a '" + s->name + "' session, this command needs '" +
                       expected_session + "'");
    p.left = s->left;
    p.right = s->right;
    p.indices = s->indices;
    p.session = *s;
    return p;
  }
  if (!a.has("left") || !a.has("right")) return makeError("give --left and --right image patterns, or --dataset");
  auto l = expandGlob(a.get("left"), "left");
  if (!l) return l.error();
  auto r = expandGlob(a.get("right"), "right");
  if (!r) return r.error();
  p.left = *l;
  p.right = *r;
  for (size_t i = 0; i < p.left.size(); ++i) p.indices.push_back(int(i));
  return p;
}

// --- reports -----------------------------------------------------------------------------

json cameraJson(const PinholeCamera& c) {
  return {{"width", c.width}, {"height", c.height}, {"fx", c.K(0, 0)}, {"fy", c.K(1, 1)},
          {"cx", c.K(0, 2)}, {"cy", c.K(1, 2)}, {"distortion", c.distortion}};
}

json rejectedJson(const std::vector<RejectedView>& r) {
  json j = json::array();
  for (const auto& v : r) j.push_back({{"view", v.source}, {"reason", v.reason}});
  return j;
}

json coverageJson(const Coverage& c) {
  return {{"hull_fraction", c.hull_fraction}, {"cell_fraction", c.cell_fraction},
          {"grid", std::to_string(c.grid_cols) + "x" + std::to_string(c.grid_rows)}};
}

json intrinsicsJson(const IntrinsicsResult& r) {
  json views = json::array();
  for (const auto& v : r.views) views.push_back({{"view", v.source}, {"rms_px", v.rms_px}, {"used", v.used}});
  return {{"camera", cameraJson(r.camera)}, {"rms_px", r.rms_px}, {"views_used", r.views_used},
          {"views", views}, {"rejected", rejectedJson(r.rejected)}, {"coverage", coverageJson(r.coverage)}};
}

json transformJson(const RigidTransform& T) { return {{"R", toJson(T.R)}, {"T", toJson(T.t)}}; }

json axisJson(const AxisErrors<3>& e) {
  return {{"max_abs_m", toJson(Vec3(e.max_abs))}, {"rmse_m", toJson(Vec3(e.rmse))},
          {"rmse_norm_m", e.rmse_norm}, {"max_norm_m", e.max_norm}, {"points", e.count}};
}

std::string nowUtc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", std::gmtime(&t));
  return buf;
}

// Writes the report, then records the calibration in the store (a copy of the result file
// under DIR/calibrations/, so the store owns what it points to).
int finish(const Args& a, const std::string& kind, const std::string& out_file, json report) {
  report["kind"] = kind;
  report["output"] = out_file;
  if (a.has("store")) {
    auto store = db::Store::open(a.get("store"), db::OpenMode::Create);
    if (!store) return fail(store.message());
    const fs::path dir = fs::path(store->dir()) / "calibrations";
    std::error_code ec;
    fs::create_directories(dir, ec);
    const fs::path copy = dir / (kind + "-" + nowUtc() + fs::path(out_file).extension().string());
    fs::copy_file(out_file, copy, fs::copy_options::overwrite_existing, ec);
    if (ec) return fail(copy.string() + ": cannot copy the calibration into the store: " + ec.message());
    db::CalibrationRecord rec;
    rec.kind = kind;
    rec.file = fs::relative(copy, store->dir()).string();
    rec.metrics_json = report.value("metrics", json::object()).dump();
    rec.active = true;
    rec.created_by = a.get("user");
    auto id = store->addCalibration(rec);
    if (!id) return fail(id.message());
    report["store"] = {{"dir", store->dir()}, {"calibration_id", *id}, {"file", rec.file}, {"active", true}};
    std::cout << "recorded " << kind << " calibration " << *id << " in " << store->dir() << " (active)\n";
  }
  if (a.has("json"))
    if (auto s = writeJsonFile(report, a.get("json")); !s) return fail(s.message());
  return kExitOk;
}

// --- subcommands -------------------------------------------------------------------------

int runIntrinsics(const Args& a) {
  const std::string path = kPath + " intrinsics";
  Expected<std::vector<std::string>> files = std::vector<std::string>{};
  Expected<BoardSpec> board = boardFrom(a);
  if (a.has("dataset")) {
    // One camera of a recorded checkerboard session (calib-stereo or calib-robot).
    auto s = readCalibrationSession(a.get("dataset"));
    if (!s) return fail(s.message());
    if (!s->has_board) return fail("--dataset " + a.get("dataset") + ": a '" + s->name + "' session has no checkerboard");
    const std::string cam = a.get("camera");
    if (cam != "left" && cam != "right") return usageError(path, "--camera must be left or right");
    files = cam == "left" ? s->left : s->right;
    if (!a.has("board")) board = s->board;
  } else if (a.has("images")) {
    files = expandGlob(a.get("images"), "images");
  } else {
    return usageError(path, "give --images GLOB or --dataset DIR");
  }
  if (!board) return usageError(path, board.message());
  if (!files) return fail(files.message());
  std::vector<BoardDetection> views;
  std::vector<RejectedView> not_found;
  for (const auto& f : *files) {
    auto d = detectCheckerboardInFile(f, *board);
    if (d) views.push_back(std::move(*d));
    else if (d.message().find("cannot read") != std::string::npos) return fail(d.message());
    else not_found.push_back({f, d.message()});
  }
  IntrinsicsOptions o;
  if (a.has("rational")) o.model = DistortionModel::Rational;
  if (a.has("no-reject")) o.rejection.enabled = false;
  auto r = calibrateIntrinsics(views, *board, o);
  if (!r) {
    std::string msg = r.message();
    for (const auto& nf : not_found) msg += "\n  " + nf.reason;
    return fail(msg);
  }
  if (auto s = writeCameraFile(r->camera, a.get("name"), a.get("out")); !s) return fail(s.message());
  for (const auto& nf : not_found) std::cerr << "warning: " << nf.reason << " (view skipped)\n";
  for (const auto& rj : r->rejected) std::cerr << "warning: " << rj.source << ": " << rj.reason << " (view rejected)\n";
  std::cout << "intrinsics from " << r->views_used << " views: rms " << r->rms_px << " px, fx "
            << r->camera.K(0, 0) << " fy " << r->camera.K(1, 1) << ", coverage "
            << 100 * r->coverage.hull_fraction << " %; wrote " << a.get("out") << "\n";
  json rep = intrinsicsJson(*r);
  rep["not_found"] = rejectedJson(not_found);
  rep["metrics"] = {{"rms_px", r->rms_px}, {"views", r->views_used}, {"coverage", r->coverage.hull_fraction}};
  return finish(a, "intrinsics", a.get("out"), rep);
}

int runStereo(const Args& a) {
  const std::string path = kPath + " stereo";
  auto pairs = pairsFrom(a, "calib-stereo");
  if (!pairs) return fail(pairs.message());
  BoardSpec board;
  if (pairs->session && pairs->session->has_board && !a.has("board")) {
    board = pairs->session->board;
  } else {
    auto b = boardFrom(a);
    if (!b) return usageError(path, b.message());
    board = *b;
  }
  auto det = detectPairs(pairs->left, pairs->right, board);
  if (!det) return fail(det.message());
  StereoCalibrationOptions o;
  o.refine_intrinsics = !a.has("fix-intrinsics");
  if (a.has("no-reject")) {
    o.intrinsics.rejection.enabled = false;
    o.rejection.enabled = false;
  }
  if (a.has("rational")) o.intrinsics.model = DistortionModel::Rational;
  auto r = calibrateStereo(det->left, det->right, board, o);
  if (!r) {
    std::string msg = r.message();
    for (const auto& nf : det->rejected) msg += "\n  " + nf.reason;
    return fail(msg);
  }
  if (auto s = writeRigFile(r->rig, a.get("out")); !s) return fail(s.message());
  std::vector<RejectedView> rejected = det->rejected;
  rejected.insert(rejected.end(), r->rejected.begin(), r->rejected.end());
  for (const auto& rj : rejected) std::cerr << "warning: " << rj.source << ": " << rj.reason << "\n";
  std::cout << "stereo from " << r->pairs_used << " of " << pairs->left.size() << " pairs: rms "
            << r->rms_stereo_px << " px (L " << r->rms_left_px << ", R " << r->rms_right_px
            << "), epipolar " << r->epipolar_mean_px << " px, baseline " << r->rig.baseline()
            << " m; wrote " << a.get("out") << "\n";
  json views = json::array();
  for (const auto& v : r->views)
    views.push_back({{"left", v.left}, {"right", v.right}, {"rms_left_px", v.rms_left_px},
                     {"rms_right_px", v.rms_right_px}, {"epipolar_px", v.epipolar_px}});
  json rep = {{"pairs_given", int(pairs->left.size())}, {"pairs_used", r->pairs_used},
              {"rms_left_px", r->rms_left_px}, {"rms_right_px", r->rms_right_px},
              {"rms_stereo_px", r->rms_stereo_px}, {"epipolar_mean_px", r->epipolar_mean_px},
              {"epipolar_measure", "OpenCV stereo_calib sample: mean over corner pairs of |x_L.l_L| + |x_R.l_R|, "
                                   "points undistorted with cv::undistortPoints(P=K)"},
              {"baseline_m", r->rig.baseline()}, {"R_LR", toJson(r->rig.right_to_left.R)},
              {"t_LR", toJson(r->rig.right_to_left.t)}, {"left", cameraJson(r->rig.left)},
              {"right", cameraJson(r->rig.right)}, {"intrinsics_refined", o.refine_intrinsics},
              {"views", views}, {"rejected", rejectedJson(rejected)},
              {"mono", {{"left", intrinsicsJson(r->left_mono)}, {"right", intrinsicsJson(r->right_mono)}}}};
  rep["metrics"] = {{"rms_stereo_px", r->rms_stereo_px}, {"epipolar_mean_px", r->epipolar_mean_px},
                    {"baseline_m", r->rig.baseline()}, {"pairs_used", r->pairs_used}};
  return finish(a, db::kCalibStereo, a.get("out"), rep);
}

int runWand(const Args& a) {
  const std::string path = kPath + " wand";
  auto pairs = pairsFrom(a, "calib-wand");
  if (!pairs) return fail(pairs.message());
  std::string li = a.get("left-intrinsics"), ri = a.get("right-intrinsics");
  double led = 0;
  if (pairs->session) {
    if (li.empty()) li = pairs->session->left_intrinsics;
    if (ri.empty()) ri = pairs->session->right_intrinsics;
    led = pairs->session->led_distance_m;
  }
  if (a.has("led-distance")) {
    auto d = a.number("led-distance");
    if (!d) return usageError(path, d.message());
    led = *d;
  }
  if (li.empty() || ri.empty()) return usageError(path, "give --left-intrinsics and --right-intrinsics (camera files)");
  if (!(led > 0)) return usageError(path, "give --led-distance METRES (> 0)");
  auto L = readCameraFile(li);
  if (!L) return fail(L.message());
  auto R = readCameraFile(ri);
  if (!R) return fail(R.message());
  WandCalibrationOptions o;
  o.led_distance_m = led;
  auto det = detectWandFrames(pairs->left, pairs->right, o.detection);
  if (!det) return fail(det.message());
  for (const auto& s : det->skipped) std::cerr << "warning: frame skipped: " << s.reason << "\n";
  auto r = calibrateWand(det->frames, *L, *R, o);
  if (!r) return fail(r.message());
  if (auto s = writeRigFile(r->rig, a.get("out")); !s) return fail(s.message());
  std::vector<RejectedView> skipped = det->skipped;
  skipped.insert(skipped.end(), r->skipped.begin(), r->skipped.end());
  std::cout << "wand: " << r->frames_used << " of " << pairs->left.size() << " frames, baseline "
            << r->baseline_m << " m, reprojection rms L " << r->rms_left_px << " R " << r->rms_right_px
            << " px; wrote " << a.get("out") << "\n";
  json frames = json::array();
  for (const auto& f : r->frames) frames.push_back({{"frame", f.source}, {"rms_px", f.rms_px}});
  json rep = {{"frames_given", int(pairs->left.size())}, {"frames_used", r->frames_used},
              {"baseline_m", r->baseline_m}, {"baseline_before_refinement_m", r->initial_baseline_m},
              {"rms_left_px", r->rms_left_px}, {"rms_right_px", r->rms_right_px},
              {"rms_before_refinement_px", r->initial_rms_px}, {"led_distance_m", led},
              {"led_distance_rms_m", r->led_distance_rms_m}, {"R_LR", toJson(r->rig.right_to_left.R)},
              {"t_LR", toJson(r->rig.right_to_left.t)}, {"frames", frames}, {"skipped", rejectedJson(skipped)}};
  rep["metrics"] = {{"baseline_m", r->baseline_m}, {"rms_left_px", r->rms_left_px},
                    {"rms_right_px", r->rms_right_px}, {"frames_used", r->frames_used}};
  return finish(a, db::kCalibStereo, a.get("out"), rep);
}

int runRobot(const Args& a) {
  const std::string path = kPath + " robot";
  auto pairs = pairsFrom(a, "calib-robot");
  if (!pairs) return fail(pairs.message());
  std::string rig_file = a.get("rig"), poses_file = a.get("poses");
  BoardSpec board;
  double offset = 0;
  if (pairs->session) {
    if (rig_file.empty()) rig_file = pairs->session->rig_file;
    if (poses_file.empty()) poses_file = pairs->session->robot_poses_file;
    board = pairs->session->board;
    offset = pairs->session->board_offset_m;
  }
  if (a.has("board")) {
    auto b = boardFrom(a);
    if (!b) return usageError(path, b.message());
    board = *b;
  } else if (!pairs->session) {
    return usageError(path, "give --board COLSxROWS and --square METRES");
  }
  if (a.has("offset")) {
    auto o = a.number("offset");
    if (!o) return usageError(path, o.message());
    offset = *o;
  }
  if (rig_file.empty() || poses_file.empty()) return usageError(path, "give --rig FILE and --poses FILE");
  auto rig = readRigFile(rig_file);
  if (!rig) return fail(rig.message());
  auto poses = readRobotPoses(poses_file);
  if (!poses) return fail(poses.message());
  // Every image pair needs its TCP pose: a missing one is an error, never a silent skip.
  for (size_t i = 0; i < pairs->left.size(); ++i)
    if (!poses->count(pairs->indices[i]))
      return fail("robot pose file '" + poses_file + "': no pose with index " +
                  std::to_string(pairs->indices[i]) + " for " + pairs->left[i]);
  auto det = detectPairs(pairs->left, pairs->right, board);
  if (!det) return fail(det.message());
  for (const auto& s : det->rejected) std::cerr << "warning: pose skipped: " << s.reason << "\n";
  std::vector<RobotPoseObservation> obs;
  for (size_t i = 0, k = 0; i < pairs->left.size() && k < det->left.size(); ++i)
    if (det->left[k].source == pairs->left[i]) {
      obs.push_back({pairs->indices[i], det->left[k], det->right[k]});
      ++k;
    }
  RobotCalibrationOptions o;
  o.board_offset_m = offset;
  o.refine_reprojection = !a.has("no-refine");
  auto r = calibrateRobot(*rig, obs, *poses, board, o);
  if (!r) return fail(r.message());
  const RobotMethodResult& best = r->best();
  const RigidTransform base_to_camR = best.camR_to_base.inverse();
  json out = {{"format", "panelmark-robot-calibration"}, {"format_version", 1},
              {"camR_to_robot_base", transformJson(best.camR_to_base)},
              {"robot_base_to_camR", transformJson(base_to_camR)}, {"method", best.method}};
  if (auto s = writeJsonFile(out, a.get("out")); !s) return fail(s.message());
  std::cout << "robot: " << r->poses_used << " poses, " << r->points << " corners; Arun residual rmse "
            << r->arun.residuals.rmse_norm * 1e3 << " mm (per-pose average "
            << r->average.residuals.rmse_norm * 1e3 << ", OpenCV " << r->opencv.residuals.rmse_norm * 1e3
            << "); wrote " << a.get("out") << "\n";
  json methods = json::array();
  std::vector<const RobotMethodResult*> all = {&r->arun, &r->average, &r->opencv};
  if (!r->refined.method.empty()) all.insert(all.begin() + 1, &r->refined);
  for (const auto* m : all) {
    json mj = {{"method", m->method}, {"camR_to_robot_base", transformJson(m->camR_to_base)},
               {"residuals", axisJson(m->residuals)}};
    if (m != &r->arun) {
      const auto d = compareTransforms(m->camR_to_base, r->arun.camR_to_base);
      mj["vs_arun"] = {{"rotation_deg", d.rotation_deg}, {"translation_m", d.translation_m}};
    }
    methods.push_back(mj);
  }
  json rep = {{"poses_used", r->poses_used}, {"points", r->points}, {"methods", methods},
              {"epipolar_residual_before", r->epipolar_residual_before},
              {"epipolar_residual_after_sampson", r->epipolar_residual_after},
              {"sampson_shift_px", r->sampson_shift_px}, {"flipped_poses", r->flipped_poses},
              {"per_pose_rms_m", r->per_pose_rms_m}, {"skipped", rejectedJson(det->rejected)},
              {"result_method", best.method}, {"reprojection_rms_px", {{"arun", r->arun_rms_px}, {"refined", r->refined_rms_px}}}};
  rep["metrics"] = {{"rmse_m", best.residuals.rmse_norm}, {"poses", r->poses_used}, {"method", best.method}};
  return finish(a, db::kCalibHandEye, a.get("out"), rep);
}

Expected<json> readJson(const std::string& file) {
  std::ifstream in(file);
  if (!in) return makeError(file + ": cannot open");
  try {
    json j;
    in >> j;
    return j;
  } catch (const std::exception& e) {
    return makeError(file + ": not valid JSON (" + e.what() + ")");
  }
}

template <int D>
Expected<Eigen::Matrix<double, D, Eigen::Dynamic>> pointsFrom(const json& j, const std::string& key,
                                                              const std::string& file) {
  if (!j.contains(key) || !j[key].is_array()) return makeError(file + ": missing array \"" + key + "\"");
  Eigen::Matrix<double, D, Eigen::Dynamic> m(D, long(j[key].size()));
  for (size_t i = 0; i < j[key].size(); ++i) {
    const auto& p = j[key][i];
    if (!p.is_array() || p.size() != size_t(D))
      return makeError(file + ": " + key + "[" + std::to_string(i) + "] must have " + std::to_string(D) + " numbers");
    for (int k = 0; k < D; ++k) m(k, long(i)) = p[size_t(k)].get<double>();
  }
  return m;
}

// The SLS side from pixels (--sls-mfs) or from the dataset's SLS images and clicks; the SSPME
// side from --camR-mfs or from the set-up controller on the dataset's init view.
struct SlsInputs {
  Points3 sls_cloud;        // matched MFs only, SLS left frame
  std::vector<int> mfs;     // their MF indices (click order)
  Points3 camR;             // the same MFs, CamR
  json sls_pair;            // per-MF matching report (images only)
};

Expected<Points3> camRMfsFrom(const Args& a, const std::optional<Dataset>& ds) {
  if (a.has("camR-mfs")) {
    auto cam = readJson(a.get("camR-mfs"));
    if (!cam) return cam.error();
    return pointsFrom<3>(*cam, "mf_3d", a.get("camR-mfs"));
  }
  if (!ds) return makeError("give --camR-mfs, or --dataset to take the SSPME MFs from its set-up");
  // The panel at its initialization pose: the pose truth/transforms.json's link refers to.
  auto il = ds->loadInitFrame(0, View::Left), ir = ds->loadInitFrame(0, View::Right);
  auto bl = ds->loadBackground(0, View::Left), br = ds->loadBackground(0, View::Right);
  for (auto* m : {&il, &ir, &bl, &br})
    if (!*m) return m->error();
  auto setup = runSetup(SetupInput{ds->station.panel_type, *il, *ir, *bl, *br, ds->init_clicks.points}, ds->sspme);
  if (!setup) return makeError("--dataset " + a.get("dataset") + ": SSPME set-up: " + setup.message());
  return setup->data.mf_3d;
}

Expected<SlsInputs> slsInputsFrom(const Args& a) {
  std::optional<Dataset> ds;
  if (a.has("dataset")) {
    auto d = openDataset(a.get("dataset"));
    if (!d) return d.error();
    ds = std::move(*d);
  }
  auto camR = camRMfsFrom(a, ds);
  if (!camR) return camR.error();
  SlsInputs in;
  if (a.has("sls-mfs")) {
    if (!a.has("sls-rig") && !ds) return makeError("--sls-mfs needs --sls-rig (or --dataset for its calib/sls.yml)");
    Expected<StereoRig> rig = a.has("sls-rig") ? readRigFile(a.get("sls-rig")) : Expected<StereoRig>(ds->sls);
    if (!rig) return rig.error();
    auto px = readJson(a.get("sls-mfs"));
    if (!px) return px.error();
    auto left = pointsFrom<2>(*px, "mf_left", a.get("sls-mfs"));
    if (!left) return left.error();
    auto right = pointsFrom<2>(*px, "mf_right", a.get("sls-mfs"));
    if (!right) return right.error();
    auto sls = triangulateSlsMfs(*rig, *left, *right);
    if (!sls) return sls.error();
    if (sls->cols() != camR->cols())
      return makeError(a.get("sls-mfs") + ": " + std::to_string(sls->cols()) + " SLS MFs but " +
                       std::to_string(camR->cols()) + " CamR MFs");
    in.sls_cloud = *sls;
    in.camR = *camR;
    for (long i = 0; i < sls->cols(); ++i) in.mfs.push_back(int(i));
    return in;
  }
  if (!ds) return makeError("give --sls-mfs (SLS pixels), or --dataset to match the MFs in its SLS images");
  auto sl = ds->loadSlsFrame(View::Left), sr = ds->loadSlsFrame(View::Right);
  if (!sl) return sl.error();
  if (!sr) return sr.error();
  auto link = runSlsLink(*sl, *sr, ds->sls_clicks.points, ds->sls, *camR);
  if (!link) return makeError("--dataset " + a.get("dataset") + ": " + link.message());
  in.mfs = link->mfs;
  in.sls_cloud.resize(3, long(in.mfs.size()));
  in.camR.resize(3, long(in.mfs.size()));
  for (size_t k = 0; k < in.mfs.size(); ++k) {
    in.sls_cloud.col(long(k)) = link->mf_sls_left.col(in.mfs[k]);
    in.camR.col(long(k)) = camR->col(in.mfs[k]);
  }
  json per = json::array();
  const SlsMfMatches& m = link->matches;
  for (size_t i = 0; i < m.matched.size(); ++i)
    per.push_back({{"mf", i}, {"matched", bool(m.matched[i])}, {"left_px", {m.left[i].x(), m.left[i].y()}},
                   {"right_px", {m.right[i].x(), m.right[i].y()}},
                   {"epipolar_px", std::isfinite(m.epipolar_px[i]) ? json(m.epipolar_px[i]) : json(nullptr)},
                   {"why_not", m.why_not[i]}});
  in.sls_pair = {{"matched", m.matchedCount()}, {"mfs", per}};
  return in;
}

// The link's results against the simulator's truth of `dataset` (MF indices in.mfs). Returns the
// report block and the `transferred` measure of Arun and of the three-point variant.
Expected<std::pair<json, std::array<AxisErrors<3>, 2>>> slsAccuracyFrom(const std::string& dataset,
                                                                          const SlsInputs& in,
                                                                          const SlsLinkResult& arun,
                                                                          const SlsLinkResult& three) {
  auto t = openTruth(dataset);
  if (!t) return t.error();
  const long n = long(in.mfs.size());
  SlsLinkTruth truth{t->sls_left_to_camR, Points3(3, n), Points3(3, n)};
  for (long k = 0; k < n; ++k) {
    const int i = in.mfs[size_t(k)];
    if (i >= t->sls.mf_3d.cols() || i >= t->init.mf_3d.cols())
      return makeError(dataset + "/truth: MF " + std::to_string(i) + " is not in truth/sls.json and truth/init.json");
    truth.mf_sls_left.col(k) = t->sls.mf_3d.col(i);
    truth.mf_camR.col(k) = t->init.mf_3d.col(i);
  }
  json out = {{"measure", "transferred: Q * (SLS MFs as measured) vs the true CamR MFs at the init pose (issue 6); "
                          "link_at_mfs: Q * (true SLS MFs) vs the true CamR MFs; sls_mfs (CamR axes), sspme_mfs: "
                          "the inputs vs truth; fit_residual: Table 6.1 (vs the SSPME MFs)"}};
  std::array<AxisErrors<3>, 2> transferred;
  int k = 0;
  for (const auto& [name, r] : {std::pair<const char*, const SlsLinkResult*>{"arun", &arun}, {"three_point", &three}}) {
    auto acc = slsLinkAccuracy(r->sls_left_to_camR, in.sls_cloud, in.camR, truth);
    if (!acc) return acc.error();
    out[name] = {{"transferred", axisJson(acc->transferred)}, {"link_at_mfs", axisJson(acc->link_at_mfs)},
                 {"sls_mfs", axisJson(acc->sls_mfs)}, {"sspme_mfs", axisJson(acc->sspme_mfs)},
                 {"fit_residual", axisJson(acc->fit_residual)}};
    transferred[size_t(k++)] = acc->transferred;
  }
  return std::make_pair(out, transferred);
}

int runSls(const Args& a) {
  const std::string path = kPath + " sls";
  const std::string method = a.get("method");
  if (method != "arun" && method != "three-point") return usageError(path, "--method must be arun or three-point");
  if (!a.has("dataset") && (!a.has("sls-rig") || !a.has("sls-mfs") || !a.has("camR-mfs")))
    return usageError(path, "give --sls-rig, --sls-mfs and --camR-mfs, or --dataset");
  auto in = slsInputsFrom(a);
  if (!in) return fail(in.message());
  auto arun = estimateSlsLink(in->sls_cloud, in->camR);
  if (!arun) return fail(arun.message());
  auto three = estimateSlsLinkThreePoint(in->sls_cloud, in->camR);
  if (!three) return fail(three.message());
  // points_used as MF indices (click order).
  for (auto* r : {&*arun, &*three})
    for (int& u : r->points_used) u = in->mfs[size_t(u)];
  const SlsLinkResult& chosen = method == "arun" ? *arun : *three;
  json out = {{"format", "panelmark-sls-link"}, {"format_version", 1}, {"method", method},
              {"sls_left_to_camR", transformJson(chosen.sls_left_to_camR)}};
  if (auto s = writeJsonFile(out, a.get("out")); !s) return fail(s.message());
  auto mm = [](const AxisErrors<3>& e) {
    std::ostringstream o;
    o.precision(3);
    o << 1e3 * e.rmse.x() << " / " << 1e3 * e.rmse.y() << " / " << 1e3 * e.rmse.z() << " mm";
    return o.str();
  };
  std::cout << "SLS link (" << method << ") from " << in->mfs.size() << " MFs in " << chosen.elapsed_ms
            << " ms: fit residual (Table 6.1, transferred vs the SSPME MFs) rmse x/y/z " << mm(chosen.transfer_errors);
  // A simulator dataset carries the answer: issue 6's measure (the transferred MFs vs the true
  // CamR MFs) and its breakdown (sls_link_accuracy.h). A dataset without truth/ is a real one.
  json truth_rep;
  if (a.has("dataset") && fs::exists(fs::path(a.get("dataset")) / "truth")) {
    auto acc = slsAccuracyFrom(a.get("dataset"), *in, *arun, *three);
    if (!acc) {
      truth_rep = {{"error", acc.message()}};
    } else {
      truth_rep = acc->first;
      std::cout << "; vs truth: transferred MFs rmse x/y/z " << mm(method == "arun" ? acc->second[0] : acc->second[1]);
    }
  }
  std::cout << "; wrote " << a.get("out") << "\n";
  auto res = [](const SlsLinkResult& r) {
    return json{{"sls_left_to_camR", transformJson(r.sls_left_to_camR)}, {"transfer_errors", axisJson(r.transfer_errors)},
                {"points_used", r.points_used}, {"elapsed_ms", r.elapsed_ms}};
  };
  json rep = {{"mfs", in->mfs.size()}, {"mfs_used", in->mfs}, {"method", method}, {"arun", res(*arun)},
              {"three_point", res(*three)}};
  if (!in->sls_pair.is_null()) rep["sls_pair"] = in->sls_pair;
  if (!truth_rep.is_null()) rep["truth"] = truth_rep;
  rep["metrics"] = {{"rmse_m", toJson(Vec3(chosen.transfer_errors.rmse))}, {"mfs", in->mfs.size()}};
  return finish(a, db::kCalibSls, a.get("out"), rep);
}

std::vector<Option> common(std::vector<Option> own) {
  own.push_back({"out", "FILE", "calibration file to write", false, true});
  own.push_back({"json", "FILE", "write the report (figures, per-view errors, rejections) as JSON (docs/formats.md)"});
  own.push_back({"store", "DIR", "record the calibration in this station store as the active one"});
  own.push_back({"user", "NAME", "who made the calibration, with --store [default: $USER, else panelmark]"});
  return own;
}

const Option kBoard{"board", "COLSxROWS", "checkerboard inner corners, e.g. 9x6 (required without --dataset)"};
const Option kSquare{"square", "METRES", "checkerboard square side", false, false, "0.025"};
Option sessionOption(const std::string& sessions) {
  return {"dataset", "DIR", "a recorded " + sessions + " session (panelmark sim --scenario " + sessions + ") instead of the globs"};
}
const Option kLeft{"left", "GLOB", "CamL images (quoted pattern, sorted)"};
const Option kRight{"right", "GLOB", "CamR images (quoted pattern, sorted)"};

}  // namespace

Command makeCalibrateCommand() {
  Command intrinsics{.name = "intrinsics",
                     .summary = "One camera's intrinsics from checkerboard views (Zhang).",
                     .options = common({{"images", "GLOB", "checkerboard images (quoted pattern)"},
                                        {"dataset", "DIR", "a recorded calib-stereo or calib-robot session instead of --images"},
                                        {"camera", "left|right", "with --dataset: which camera", false, false, "left"},
                                        {"board", "COLSxROWS", "checkerboard inner corners (with --dataset: the session's board)", false, false, "9x6"},
                                        kSquare,
                                        {"name", "NAME", "camera name stored in the file", false, false, "camera"},
                                        {"rational", "", "8-coefficient rational distortion model"},
                                        {"no-reject", "", "keep outlier views"}}),
                     .run = runIntrinsics};
  Command stereo{.name = "stereo",
                 .summary = "Stereo rig (CamR -> CamL) from checkerboard pairs.",
                 .options = common({kLeft, kRight, sessionOption("calib-stereo"),
                                    {"board", "COLSxROWS", "checkerboard inner corners (with --dataset: the session's board)", false, false, "9x6"},
                                    kSquare,
                                    {"fix-intrinsics", "", "hold the per-camera intrinsics fixed"},
                                    {"rational", "", "8-coefficient rational distortion model"},
                                    {"no-reject", "", "keep outlier views"}}),
                 .details = "With --dataset and no --board, the session's board is used.",
                 .run = runStereo};
  Command wand{.name = "wand",
               .summary = "Stereo extrinsics from an LED wand (thesis 3.4).",
               .options = common({kLeft, kRight, sessionOption("calib-wand"),
                                  {"left-intrinsics", "FILE", "CamL camera file (calibrate intrinsics) [with --dataset: the session's]"},
                                  {"right-intrinsics", "FILE", "CamR camera file [with --dataset: the session's]"},
                                  {"led-distance", "METRES", "distance between the two LEDs [with --dataset: the session's]"}}),
               .run = runWand};
  Command robot{.name = "robot",
                .summary = "Robot base <-> CamR from a board on the gripper (thesis 6.2.1).",
                .options = common({kLeft, kRight, sessionOption("calib-robot"), kBoard, kSquare,
                                   {"offset", "METRES", "board offset along the tool Z [default: 0; with --dataset: the session's]"},
                                   {"rig", "FILE", "the SSPME rig file [with --dataset: the session's]"},
                                   {"poses", "FILE", "robot pose file (docs/calibration.md) [with --dataset: the session's]"},
                                   {"no-refine", "", "keep the thesis's Arun result (no reprojection refinement)"}}),
                .run = runRobot};
  Command sls{.name = "sls",
              .summary = "SLS left camera -> CamR from matched MFs (thesis 6.2.2).",
              .options = common({{"sls-rig", "FILE", "the SLS rig file [with --dataset: its calib/sls.yml]"},
                                 {"sls-mfs", "FILE", "JSON with mf_left, mf_right (SLS pixels)"},
                                 {"camR-mfs", "FILE", "JSON with mf_3d (the SSPME MFs in CamR, metres, same order)"},
                                 {"dataset", "DIR", "a station dataset: SLS MFs matched in its sls/ images from "
                                                    "its clicks; without --camR-mfs, the SSPME MFs from the "
                                                    "set-up of its init/ view"},
                                 {"method", "NAME", "arun or three-point", false, false, "arun"}}),
              .run = runSls};
  return Command{.name = "calibrate",
                 .summary = "Calibrations: intrinsics, stereo, wand, robot, sls.",
                 .subcommands = {intrinsics, stereo, wand, robot, sls}};
}

}  // namespace pm::cli
