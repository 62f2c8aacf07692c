// The simulated calibration sessions (issue 6), rendered with known answers. Layout of a
// session folder (docs/calibration.md):
//   session.json   what was recorded: board / wand / robot parameters and the image pairs
//   images/        NNNNNN_L.png, NNNNNN_R.png
//   calib/         inputs a real installer would already have (intrinsics for the wand, the
//                  SSPME rig and the TCP poses for the robot)
//   truth/         the answers (rig.yml, robot.json, views.json), never read by calibrations
#include "engine/sim/calibration_sessions.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/calib/intrinsics_file.h"
#include "engine/calib/robot_poses.h"
#include "engine/core/version.h"
#include "engine/geometry/rig_file.h"
#include "engine/sim/board_renderer.h"
#include "engine/station/default_rigs.h"

namespace pm::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json poseJson(const RigidTransform& T) {
  json j;
  j["R"] = json::array();
  for (int i = 0; i < 9; ++i) j["R"].push_back(T.R(i / 3, i % 3));
  j["T"] = {T.t.x(), T.t.y(), T.t.z()};
  return j;
}

Status writeJson(const json& j, const fs::path& path) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return makeError(path.string() + ": cannot write");
    out << j.dump(2) << "\n";
    if (!out) return makeError(path.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return makeError(path.string() + ": " + ec.message());
  return Status::success();
}

Status writeImage(const cv::Mat& img, const fs::path& path) {
  try {
    if (!cv::imwrite(path.string(), img)) return makeError(path.string() + ": cannot write the image");
  } catch (const cv::Exception& e) {
    return makeError(path.string() + ": " + e.what());
  }
  return Status::success();
}

std::string pairName(int i, const char* side) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d_%s.png", i, side);
  return buf;
}

// Settings (--set key=value) with defaults; an unparsable number is an error naming the key.
class Settings {
 public:
  explicit Settings(const std::map<std::string, std::string>& s) : s_(s) {}
  Expected<double> number(const std::string& key, double fallback) {
    used_.insert(key);
    auto it = s_.find(key);
    if (it == s_.end()) return fallback;
    try {
      size_t pos = 0;
      const double v = std::stod(it->second, &pos);
      if (pos != it->second.size() || !std::isfinite(v)) throw std::invalid_argument("");
      return v;
    } catch (const std::exception&) {
      return makeError("setting " + key + "=" + it->second + ": not a number");
    }
  }
  Status checkAllKnown(const std::string& session) const {
    for (const auto& [k, v] : s_)
      if (!used_.count(k)) return makeError("session " + session + ": unknown setting '" + k + "'");
    return Status::success();
  }

 private:
  const std::map<std::string, std::string>& s_;
  std::set<std::string> used_;
};

// Board (or wand) orientation facing the camera: tilts about X and Y, roll about Z.
Mat3 facingRotation(double tilt_x, double tilt_y, double roll) {
  return (Eigen::AngleAxisd(tilt_x, Vec3::UnitX()) * Eigen::AngleAxisd(tilt_y, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitZ())).toRotationMatrix();
}

bool allInside(const PinholeCamera& cam, const Points3& pts_cam, double margin) {
  for (long i = 0; i < pts_cam.cols(); ++i) {
    const Vec2 p = cam.project(pts_cam.col(i));
    if (!p.allFinite() || !cam.contains(p, margin)) return false;
  }
  return true;
}

Points3 boardCorners(const BoardPattern& p) {
  Points3 c(3, p.cols * p.rows);
  for (int r = 0; r < p.rows; ++r)
    for (int k = 0; k < p.cols; ++k) c.col(r * p.cols + k) << k * p.square_m, r * p.square_m, 0.0;
  return c;
}

// A board pose (board -> CamR) seen entirely by both cameras, by rejection sampling.
Expected<RigidTransform> sampleBoardPose(const StereoRig& rig, const BoardPattern& p, double z_lo,
                                         double z_hi, double max_tilt, double max_roll,
                                         std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const Points3 corners = boardCorners(p);
  const Vec3 centre_board((p.cols - 1) * p.square_m / 2, (p.rows - 1) * p.square_m / 2, 0);
  // Board pixels extend one square beyond the corners plus the margin: keep them inside too.
  Points3 outline(3, 4);
  const double e = p.square_m + p.margin_m;
  outline << -e, (p.cols - 1) * p.square_m + e, -e, (p.cols - 1) * p.square_m + e,
      -e, -e, (p.rows - 1) * p.square_m + e, (p.rows - 1) * p.square_m + e, 0, 0, 0, 0;
  for (int attempt = 0; attempt < 20000; ++attempt) {
    const double z = z_lo + (z_hi - z_lo) * U(rng);
    const Vec2 pix(rig.right.width * (0.1 + 0.8 * U(rng)), rig.right.height * (0.1 + 0.8 * U(rng)));
    const Vec3 centre = rig.right.ray(pix) * z;
    const Mat3 R = facingRotation(max_tilt * (2 * U(rng) - 1), max_tilt * (2 * U(rng) - 1),
                                  max_roll * (2 * U(rng) - 1));
    const RigidTransform T{R, centre - R * centre_board};
    const Points3 inR = T.applyAll(corners);
    const Points3 inL = rig.right_to_left.applyAll(inR);
    if (allInside(rig.right, inR, 12) && allInside(rig.left, inL, 12) &&
        allInside(rig.right, T.applyAll(outline), -40) && allInside(rig.left, rig.right_to_left.applyAll(T.applyAll(outline)), -40))
      return T;
  }
  return makeError("could not place a checkerboard in both views (board too large for the rig?)");
}

// Corner offsets (board metres) equivalent to `sigma_px` pixels in CamR at the board's depth.
std::vector<Eigen::Vector2d> cornerJitter(const BoardPattern& p, const RigidTransform& board_to_cam,
                                          double f_px, double sigma_px, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<Eigen::Vector2d> off;
  const Points3 c = board_to_cam.applyAll(boardCorners(p));
  for (long i = 0; i < c.cols(); ++i) {
    const double s = sigma_px * c(2, i) / f_px;
    off.emplace_back(N(rng) * s, N(rng) * s);
  }
  return off;
}

struct Common {
  fs::path dir;
  json session;
};

Expected<Common> start(const CalibrationSessionRequest& r) {
  Common c;
  c.dir = r.out_dir;
  std::error_code ec;
  for (const char* sub : {"images", "calib", "truth"}) {
    fs::create_directories(c.dir / sub, ec);
    if (ec) return makeError(r.out_dir + ": cannot create '" + sub + "': " + ec.message());
  }
  c.session["format"] = "panelmark-calibration-session";
  c.session["format_version"] = 1;
  c.session["session"] = r.name;
  c.session["seed"] = r.seed;
  c.session["created_by"] = std::string("panelmark sim ") + PANELMARK_VERSION;
  c.session["parameters"] = json::object();
  for (const auto& [k, v] : r.settings) c.session["parameters"][k] = v;
  return c;
}

BoardRenderOptions renderOptions(Settings& s, Status& st) {
  BoardRenderOptions o;
  auto noise = s.number("noise.sigma", o.noise_sigma_grey);
  auto blur = s.number("blur.sigma", o.blur_sigma_px);
  if (!noise) st = noise.error();
  else o.noise_sigma_grey = *noise;
  if (!blur) st = blur.error();
  else o.blur_sigma_px = *blur;
  return o;
}

json boardJson(const BoardPattern& p) {
  return {{"cols", p.cols}, {"rows", p.rows}, {"square_m", p.square_m}, {"margin_m", p.margin_m}};
}

// ---- calib-stereo: a large board at an installer's distances, seen by both cameras --------
Status renderStereo(const CalibrationSessionRequest& r) {
  Settings s(r.settings);
  auto c = start(r);
  if (!c) return c.error();
  Status st;
  const BoardRenderOptions ro = renderOptions(s, st);
  auto square = s.number("board.square_m", 0.1);
  auto zlo = s.number("board.min_distance_m", 1.9);
  auto zhi = s.number("board.max_distance_m", 3.5);
  for (auto* e : {&square, &zlo, &zhi}) if (!*e) return e->error();
  if (!st) return st;
  if (auto k = s.checkAllKnown(r.name); !k) return k;
  const StereoRig rig = defaultSspmeRig();
  BoardPattern p{9, 6, *square, 0.5 * *square};
  const int views = r.views > 0 ? r.views : 20;
  std::mt19937 rng(r.seed);
  const RayGrid raysL(rig.left), raysR(rig.right);
  json pairs = json::array(), truth_views = json::array();
  for (int i = 0; i < views; ++i) {
    auto T = sampleBoardPose(rig, p, *zlo, *zhi, 40 * M_PI / 180, 25 * M_PI / 180, rng);
    if (!T) return makeError("calib-stereo view " + std::to_string(i) + ": " + T.message());
    const RigidTransform TL = rig.right_to_left * *T;
    const cv::Mat L = renderBoard(raysL, p, TL.R, TL.t, ro, rng);
    const cv::Mat R = renderBoard(raysR, p, T->R, T->t, ro, rng);
    if (auto w = writeImage(L, c->dir / "images" / pairName(i, "L")); !w) return w;
    if (auto w = writeImage(R, c->dir / "images" / pairName(i, "R")); !w) return w;
    pairs.push_back({{"index", i}, {"left", "images/" + pairName(i, "L")}, {"right", "images/" + pairName(i, "R")}});
    truth_views.push_back({{"index", i}, {"board_to_camR", poseJson(*T)}});
  }
  c->session["board"] = boardJson(p);
  c->session["pairs"] = pairs;
  if (auto w = writeRigFile(rig, (c->dir / "truth" / "rig.yml").string()); !w) return w;
  if (auto w = writeJson({{"format", "panelmark-calibration-truth"}, {"format_version", 1}, {"views", truth_views}},
                         c->dir / "truth" / "views.json"); !w) return w;
  return writeJson(c->session, c->dir / "session.json");
}

// ---- calib-wand: two LEDs (a large and a small one) a known distance apart -----------------
void drawLed(cv::Mat& img, const Vec2& centre, double sigma, double peak) {
  const int r = int(std::ceil(5 * sigma));
  const int x0 = std::max(0, int(centre.x()) - r), x1 = std::min(img.cols - 1, int(centre.x()) + r);
  const int y0 = std::max(0, int(centre.y()) - r), y1 = std::min(img.rows - 1, int(centre.y()) + r);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double d2 = (x - centre.x()) * (x - centre.x()) + (y - centre.y()) * (y - centre.y());
      img.at<float>(y, x) += float(peak * std::exp(-0.5 * d2 / (sigma * sigma)));
    }
}

Status renderWand(const CalibrationSessionRequest& r) {
  Settings s(r.settings);
  auto c = start(r);
  if (!c) return c.error();
  auto led = s.number("wand.led_distance_m", 0.5);
  auto noise = s.number("noise.sigma", 2.0);
  auto hide_every = s.number("wand.hide_every", 12);
  for (auto* e : {&led, &noise, &hide_every}) if (!*e) return e->error();
  if (auto k = s.checkAllKnown(r.name); !k) return k;
  const StereoRig rig = defaultSspmeRig();
  const int frames = r.views > 0 ? r.views : 60;
  std::mt19937 rng(r.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<float> N(0.f, float(*noise));
  json pairs = json::array(), truth = json::array();
  const int hide = int(*hide_every);
  for (int i = 0; i < frames; ++i) {
    Vec3 A, B;
    for (int attempt = 0;; ++attempt) {
      if (attempt > 20000) return makeError("calib-wand: could not place the wand in both views");
      const double z = 2.2 + 1.8 * U(rng);
      const Vec2 pix(rig.right.width * (0.08 + 0.84 * U(rng)), rig.right.height * (0.08 + 0.84 * U(rng)));
      const Vec3 centre = rig.right.ray(pix) * z;
      Vec3 d(2 * U(rng) - 1, 2 * U(rng) - 1, 2 * U(rng) - 1);
      if (d.norm() < 0.2 || d.norm() > 1) continue;
      d.normalize();
      if (std::abs(d.z()) > 0.7) continue;  // end-on wands put the LEDs on top of each other
      A = centre + 0.5 * *led * d;
      B = centre - 0.5 * *led * d;
      Points3 both(3, 2);
      both << A, B;
      if (allInside(rig.right, both, 15) && allInside(rig.left, rig.right_to_left.applyAll(both), 15)) break;
    }
    // Now and then one LED is hidden (a hand, the wand itself): frames the calibration skips.
    const bool hide_small_left = hide > 0 && i % hide == hide / 2;
    const bool hide_large_right = hide > 0 && i % hide == hide - 1;
    json t = {{"index", i}, {"large", {A.x(), A.y(), A.z()}}, {"small", {B.x(), B.y(), B.z()}},
              {"hidden", hide_small_left ? "small_left" : hide_large_right ? "large_right" : ""}};
    for (int side = 0; side < 2; ++side) {
      const PinholeCamera& cam = side == 0 ? rig.left : rig.right;
      const Vec3 a = side == 0 ? rig.right_to_left.apply(A) : A;
      const Vec3 b = side == 0 ? rig.right_to_left.apply(B) : B;
      cv::Mat img(cam.height, cam.width, CV_32F, cv::Scalar(12));
      // Spot sizes: a 10 mm and a 4 mm diffuser seen through the lens blur, scaled with depth.
      if (!(side == 1 && hide_large_right)) drawLed(img, cam.project(a), std::max(1.2, 2.2 * 3.0 / a.z()), 900);
      if (!(side == 0 && hide_small_left)) drawLed(img, cam.project(b), std::max(0.7, 1.0 * 3.0 / b.z()), 700);
      for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) img.at<float>(y, x) += N(rng);
      cv::Mat out;
      img.convertTo(out, CV_8U);
      if (auto w = writeImage(out, c->dir / "images" / pairName(i, side == 0 ? "L" : "R")); !w) return w;
      t[side == 0 ? "large_left_px" : "large_right_px"] = {cam.project(a).x(), cam.project(a).y()};
      t[side == 0 ? "small_left_px" : "small_right_px"] = {cam.project(b).x(), cam.project(b).y()};
    }
    pairs.push_back({{"index", i}, {"left", "images/" + pairName(i, "L")}, {"right", "images/" + pairName(i, "R")}});
    truth.push_back(t);
  }
  c->session["wand"] = {{"led_distance_m", *led}, {"large_led", "blob 0"}, {"small_led", "blob 1"}};
  c->session["intrinsics"] = {{"left", "calib/left_camera.yml"}, {"right", "calib/right_camera.yml"}};
  c->session["pairs"] = pairs;
  // The wand fixes the extrinsics; the intrinsics come from each camera's own calibration.
  // Here they are the true ones, so the session measures the wand method alone.
  if (auto w = calib::writeCameraFile(rig.left, "left", (c->dir / "calib" / "left_camera.yml").string()); !w) return w;
  if (auto w = calib::writeCameraFile(rig.right, "right", (c->dir / "calib" / "right_camera.yml").string()); !w) return w;
  if (auto w = writeRigFile(rig, (c->dir / "truth" / "rig.yml").string()); !w) return w;
  if (auto w = writeJson({{"format", "panelmark-calibration-truth"}, {"format_version", 1}, {"frames", truth}},
                         c->dir / "truth" / "wand.json"); !w) return w;
  return writeJson(c->session, c->dir / "session.json");
}

// ---- calib-robot: a 3 cm board on the gripper at ~15 TCP poses (thesis 6.2.1) --------------
Status renderRobot(const CalibrationSessionRequest& r) {
  Settings s(r.settings);
  auto c = start(r);
  if (!c) return c.error();
  Status st;
  const BoardRenderOptions ro = renderOptions(s, st);
  auto corner_px = s.number("noise.corner_px", 0.3);  // issue 6: 0.3 px image noise
  auto offset = s.number("board.offset_m", 0.04);
  auto square = s.number("board.square_m", 0.03);      // thesis 6.2.1: 3 cm squares
  for (auto* e : {&corner_px, &offset, &square}) if (!*e) return e->error();
  if (!st) return st;
  if (auto k = s.checkAllKnown(r.name); !k) return k;
  const StereoRig rig = defaultSspmeRig();
  BoardPattern p{9, 6, *square, 0.5 * *square};
  const int views = r.views > 0 ? r.views : 15;
  std::mt19937 rng(r.seed);
  // The robot stands beside the conveyor, beyond the panel: base Z up (-Y of CamR), base X
  // towards the cameras, plus a few degrees of installation error.
  Mat3 base_axes_in_camR;
  base_axes_in_camR.col(0) = Vec3(0, 0, -1);
  base_axes_in_camR.col(1) = Vec3(1, 0, 0);
  base_axes_in_camR.col(2) = Vec3(0, -1, 0);
  const Mat3 install = (Eigen::AngleAxisd(0.05, Vec3(0.3, 0.9, 0.2).normalized())).toRotationMatrix();
  const RigidTransform base_to_camR{install * base_axes_in_camR, Vec3(0.9, 0.8, 3.6)};
  const RigidTransform camR_to_base = base_to_camR.inverse();
  const RayGrid raysL(rig.left), raysR(rig.right);
  // Board frame (renderer: origin at corner 0) inside the tool frame: centred, offset along Z.
  const RigidTransform board_in_tool{Mat3::Identity(),
                                     Vec3(-(p.cols - 1) * p.square_m / 2, -(p.rows - 1) * p.square_m / 2, *offset)};
  calib::RobotPoses poses;
  json pairs = json::array();
  for (int i = 0; i < views; ++i) {
    auto T = sampleBoardPose(rig, p, 2.4, 3.4, 35 * M_PI / 180, M_PI, rng);  // any roll: the wrist turns
    if (!T) return makeError("calib-robot pose " + std::to_string(i) + ": " + T.message());
    const RigidTransform tool_to_camR = *T * board_in_tool.inverse();
    poses[i] = camR_to_base * tool_to_camR;
    const auto jitter = cornerJitter(p, *T, rig.right.K(0, 0), *corner_px, rng);
    const RigidTransform TL = rig.right_to_left * *T;
    const cv::Mat L = renderBoard(raysL, p, TL.R, TL.t, ro, rng, &jitter);
    const auto jitterR = cornerJitter(p, *T, rig.right.K(0, 0), *corner_px, rng);
    const cv::Mat R = renderBoard(raysR, p, T->R, T->t, ro, rng, &jitterR);
    if (auto w = writeImage(L, c->dir / "images" / pairName(i, "L")); !w) return w;
    if (auto w = writeImage(R, c->dir / "images" / pairName(i, "R")); !w) return w;
    pairs.push_back({{"index", i}, {"left", "images/" + pairName(i, "L")}, {"right", "images/" + pairName(i, "R")}});
  }
  c->session["board"] = boardJson(p);
  c->session["board"]["offset_m"] = *offset;
  c->session["rig"] = "calib/sspme.yml";
  c->session["robot_poses"] = "calib/tcp_poses.json";
  c->session["pairs"] = pairs;
  if (auto w = writeRigFile(rig, (c->dir / "calib" / "sspme.yml").string()); !w) return w;
  if (auto w = calib::writeRobotPoses(poses, (c->dir / "calib" / "tcp_poses.json").string()); !w) return w;
  json truth = {{"format", "panelmark-calibration-truth"}, {"format_version", 1},
                {"robot_base_to_camR", poseJson(base_to_camR)}, {"camR_to_robot_base", poseJson(camR_to_base)}};
  if (auto w = writeJson(truth, c->dir / "truth" / "robot.json"); !w) return w;
  return writeJson(c->session, c->dir / "session.json");
}

}  // namespace

std::vector<std::string> calibrationSessionNames() { return {"calib-stereo", "calib-wand", "calib-robot"}; }

Status renderCalibrationSession(const CalibrationSessionRequest& request) {
  if (request.out_dir.empty()) return makeError("calibration session: no output folder given");
  if (request.name == "calib-stereo") return renderStereo(request);
  if (request.name == "calib-wand") return renderWand(request);
  if (request.name == "calib-robot") return renderRobot(request);
  return makeError("unknown calibration session '" + request.name +
                   "' (known: calib-stereo, calib-wand, calib-robot)");
}

}  // namespace pm::sim
