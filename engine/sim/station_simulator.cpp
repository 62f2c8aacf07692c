#include "engine/sim/station_simulator.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "engine/dataset/dataset_writer.h"
#include "engine/geometry/rig_file.h"
#include "engine/sim/hash_rng.h"
#include "engine/sim/panel_model.h"
#include "engine/sim/station_layout.h"
#include "engine/sim/view_renderer.h"
#include "engine/station/default_rigs.h"

namespace pm::sim {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kStageInit = 1, kStageBackground = 2, kStageFrame = 3, kStageSls = 4;
constexpr int kBackgroundFrames = 3;

struct StereoRenderer {
  const StereoRig* rig;
  ViewRenderer left, right;
  StereoRenderer(const StereoRig& r, const std::vector<Object>& bg, const Lighting& light, const RenderOptions& opt)
      : rig(&r),
        left(r.left, r.right_to_left.inverse(), bg, light, opt),
        right(r.right, RigidTransform::identity(), bg, light, opt) {}
  const ViewRenderer& view(View v) const { return v == View::Left ? left : right; }
};

TruthPose truthPose(const StereoRig& rig, const PanelModel& m, const RigidTransform& pose) {
  TruthPose t;
  t.panel_pose = pose;
  t.mf_3d = pose.applyAll(m.mf);
  for (int i = 0; i < t.mf_3d.cols(); ++i) {
    const Vec3 X = t.mf_3d.col(i);
    t.mf_right.push_back(rig.right.project(X));
    t.mf_left.push_back(rig.left.project(rig.right_to_left.apply(X)));
  }
  return t;
}

// Visible = inside the image, not covered by an occluder at the rounded pixel (agrees with the
// mask) and not hidden by the panel itself.
std::vector<bool> visibility(const ViewRenderer& vr, const std::vector<Vec2>& px, const Points3& X,
                             const Object& panel, const cv::Mat& mask) {
  const PlacedObject placed = place(panel);
  std::vector<bool> out;
  for (size_t i = 0; i < px.size(); ++i) {
    const long x = std::lround(px[i].x()), y = std::lround(px[i].y());
    bool vis = std::isfinite(px[i].x()) && x >= 0 && y >= 0 && x < vr.camera().width && y < vr.camera().height;
    if (vis) vis = mask.at<uint8_t>(static_cast<int>(y), static_cast<int>(x)) == 0;
    if (vis) {
      const V3 o = vr.cameraToWorld().t.cast<float>();
      const V3 d = X.col(static_cast<Eigen::Index>(i)).cast<float>() - o;
      Hit h;
      const float t_max = 1.0f - 0.002f / d.norm();
      vis = !intersectAll({placed}, Ray{o, d}, t_max, h);
    }
    out.push_back(vis);
  }
  return out;
}

Status saveView(const std::string& path, const cv::Mat& img) { return writeImage(path, img); }

}  // namespace

Expected<ScenarioParameters> resolveParameters(const SimulationRequest& r) {
  auto p = scenarioPreset(r.scenario);
  if (!p) return p.error();
  for (const auto& [k, v] : r.settings)
    if (auto s = applySetting(*p, k, v); !s) return s.error();
  if (r.fps != 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", r.fps);
    if (auto s = applySetting(*p, "fps", buf); !s) return makeError("--fps " + std::string(buf) + ": must be between 0.5 and 30");
  }
  if (r.frames < 0 || r.frames > 100000) return makeError("--frames " + std::to_string(r.frames) + ": must be 1..100000");
  return *p;
}

Expected<SimulationSummary> simulateDataset(const SimulationRequest& req) {
  const auto start = std::chrono::steady_clock::now();
  auto params = resolveParameters(req);
  if (!params) return params.error();
  const ScenarioParameters& p = *params;
  auto say = [&](const std::string& s) {
    if (req.progress) req.progress(s);
  };

  // Output folder: refuse to overwrite anything that holds files.
  std::error_code ec;
  const fs::path out(req.out_dir);
  if (out.empty()) return makeError("--out: no folder given");
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec)))
    return makeError(req.out_dir + ": already exists and is not empty; choose a new folder");
  const std::string tmp = req.out_dir + ".tmp-" + std::to_string(::getpid());
  fs::remove_all(tmp, ec);
  if (auto s = createDatasetFolders(tmp); !s) return s.error();
  struct Cleanup {
    std::string dir;
    bool keep = false;
    ~Cleanup() {
      std::error_code e;
      if (!keep) fs::remove_all(dir, e);
    }
  } cleanup{tmp};

  const StereoRig rig = defaultSspmeRig();
  const StereoRig sls = defaultSlsRig();
  if (auto s = writeRigFile(rig, tmp + "/calib/sspme.yml"); !s) return s.error();
  if (auto s = writeRigFile(sls, tmp + "/calib/sls.yml"); !s) return s.error();
  const RobotArm robot = stationRobot();
  if (auto s = writeRobotCalibration(tmp + "/calib/robot.json", robot.base_to_camR); !s) return s.error();

  const PanelModel panel = makePanel(p.panel_type);
  ConveyorProfile conveyor{p.speed_cm_s / 100.0, p.ramp_s};
  const int frames = req.frames > 0 ? req.frames : static_cast<int>(std::floor(conveyor.duration() * p.fps)) + 1;
  if (req.start < 0 || req.start > 100000) return makeError("--start " + std::to_string(req.start) + ": must be 0..100000");
  if (req.start > 0 && p.frame_faults) return makeError("--start cannot be combined with frames.faults");
  // Camera triggers: one is lost (dropped) and one delivered twice (repeated) with frames.faults.
  std::vector<long> captures;
  int dropped_after = -1, repeated_index = -1;
  if (p.frame_faults && frames >= 6) {
    SeededStream f(req.seed, 0xFA17ull);
    dropped_after = 1 + static_cast<int>(f.uniform() * (frames / 2 - 1));
    repeated_index = frames / 2 + 1 + static_cast<int>(f.uniform() * (frames / 2 - 2));
  }
  for (long c = req.start; static_cast<int>(captures.size()) < frames; ++c) {
    if (dropped_after >= 0 && c == dropped_after + 1) continue;  // lost
    captures.push_back(c);
  }
  const double duration = captures.back() / p.fps;

  RenderOptions ropt;
  ropt.threads = req.threads;
  Lighting nominal;
  say("rendering the static background");
  const StereoRenderer sspme(rig, stationBackground(1.0), nominal, ropt);

  Truth truth;
  truth.mf_model = panel.mf;
  truth.defects_model = panel.defects;
  truth.robot_base_to_camR = robot.base_to_camR;
  truth.init = truthPose(rig, panel, initPanelPose());
  truth.init_t = conveyor.timeAt(kInitTravel);
  const uint64_t seed = req.seed;

  // Background and init frames: the empty scene, and the panel at its initialization pose.
  for (int k = 0; k < kBackgroundFrames; ++k)
    for (View v : {View::Left, View::Right})
      if (auto s = saveView(tmp + "/background/" + frameFileName(k, v),
                            finishImage(sspme.view(v).background(1.0f), p.blur_sigma, p.noise_sigma,
                                        hashKey(seed, kStageBackground, static_cast<uint64_t>(k), static_cast<uint64_t>(v))));
          !s)
        return s.error();
  say("rendering the init frames");
  {
    const std::vector<Object> objs = {panelObject(panel, initPanelPose())};
    for (View v : {View::Left, View::Right}) {
      const RenderedView rv = sspme.view(v).render(objs, nominal, {});
      if (auto s = saveView(tmp + "/init/" + frameFileName(0, v),
                            finishImage(rv.radiance, p.blur_sigma, p.noise_sigma, hashKey(seed, kStageInit, 0, static_cast<uint64_t>(v))));
          !s)
        return s.error();
    }
  }
  SeededStream click_rng(seed, 0xC11Cull);
  Clicks init_clicks{"000000_L.png", {}};
  for (const auto& x : truth.init.mf_left)
    init_clicks.points.push_back(x + Vec2(click_rng.uniform(-3, 3), click_rng.uniform(-3, 3)));
  if (auto s = writeClicks(tmp + "/init/mf_clicks.json", init_clicks); !s) return s.error();

  // The tracking sequence.
  const std::vector<Walker> walkers = makeWalkers(p.people, duration, p.fps, seed);
  std::vector<FrameEntry> entries;
  SimulationSummary summary;
  for (int k = 0; k < frames; ++k) {
    const long capture = captures[static_cast<size_t>(k)];
    const double t = capture / p.fps;
    FrameEntry e{k, capture, t, frameFileName(k, View::Left), frameFileName(k, View::Right)};
    entries.push_back(e);
    TruthFrame tf;
    tf.index = k;
    tf.t = t;
    if (k == repeated_index) {
      // The camera delivered the previous frame's pixels again.
      tf = truth.frames.back();
      tf.index = k;
      tf.t = t;
      tf.repeated = true;
      tf.motion = RigidTransform::identity();
      for (View v : {View::Left, View::Right}) {
        fs::copy_file(tmp + "/frames/" + frameFileName(k - 1, v), tmp + "/frames/" + frameFileName(k, v), ec);
        if (!ec) fs::copy_file(tmp + "/truth/masks/" + frameFileName(k - 1, v), tmp + "/truth/masks/" + frameFileName(k, v), ec);
        if (ec) return makeError(tmp + "/frames: " + ec.message());
      }
      truth.frames.push_back(tf);
      continue;
    }
    const double s = conveyor.travelAt(t);
    const RigidTransform pose = panelPoseAt(p, s);
    const Object panel_obj = panelObject(panel, pose);
    std::vector<Object> objs = {panel_obj};
    Vec3 tcp = Vec3::Zero();
    if (p.robot) {
      const auto arm = robot.objectsAt(duration > 0 ? t / duration : 0.0, &tcp);
      objs.insert(objs.end(), arm.begin(), arm.end());
    }
    for (const auto& w : walkers) {
      const auto body = walkerObjects(w, t);
      objs.insert(objs.end(), body.begin(), body.end());
    }
    Lighting light = nominal;
    ReflectancePatch patch;
    const double tau = duration > 0 ? t / duration : 0.0;
    if (p.lighting_change > 0) {
      light.gain = static_cast<float>(1.0 - 0.35 * p.lighting_change * (0.5 - 0.5 * std::cos(2 * M_PI * tau)));
      light.lamp = true;
      light.lamp_position = V3(static_cast<float>(-0.9 + 1.8 * tau), -0.7f, 2.2f);
      light.lamp_power = static_cast<float>(0.9 * p.lighting_change);
    }
    if (p.reflectance_change > 0) {
      patch.u = static_cast<float>(panel.reflectance_patch.x());
      patch.v = static_cast<float>(panel.reflectance_patch.y());
      patch.radius = static_cast<float>(panel.reflectance_radius);
      const double ramp = std::clamp((tau - 0.3) / 0.3, 0.0, 1.0);
      patch.factor = static_cast<float>(1.0 - 0.4 * p.reflectance_change * ramp);
    }
    tf.pose = truthPose(rig, panel, pose);
    tf.conveyor_s = s;
    tf.from_init = pose * truth.init.panel_pose.inverse();
    tf.motion = truth.frames.empty() ? RigidTransform::identity() : pose * truth.frames.back().pose.panel_pose.inverse();
    for (const auto& d : panel.defects) tf.defects_3d.push_back(pose.applyAll(d));
    for (View v : {View::Left, View::Right}) {
      const ViewRenderer& vr = sspme.view(v);
      const RenderedView rv = vr.render(objs, light, patch);
      const cv::Mat img = finishImage(rv.radiance, p.blur_sigma, p.noise_sigma,
                                      hashKey(seed, kStageFrame, static_cast<uint64_t>(capture), static_cast<uint64_t>(v)));
      if (auto st = saveView(tmp + "/frames/" + frameFileName(k, v), img); !st) return st.error();
      if (auto st = saveView(tmp + "/truth/masks/" + frameFileName(k, v), rv.mask); !st) return st.error();
      const auto& px = v == View::Left ? tf.pose.mf_left : tf.pose.mf_right;
      (v == View::Left ? tf.visible_left : tf.visible_right) = visibility(vr, px, tf.pose.mf_3d, panel_obj, rv.mask);
    }
    truth.frames.push_back(tf);
    say("frame " + std::to_string(k + 1) + "/" + std::to_string(frames) + " (t = " + std::to_string(t) + " s)");
  }
  for (const auto& f : truth.frames)
    for (size_t i = 0; i < f.visible_left.size(); ++i) {
      summary.total_mf_views += 2;
      summary.occluded_mf_views += (f.visible_left[i] ? 0 : 1) + (f.visible_right[i] ? 0 : 1);
    }

  // The SLS station: the same panel, static, closer, in another pose; defects in SLS-left.
  say(req.sls_images ? "rendering the SLS view" : "the SLS view's truth (no images: --no-sls)");
  {
    const RigidTransform sls_right_pose{
        (Eigen::AngleAxisd(7 * M_PI / 180, Vec3::UnitY()) * Eigen::AngleAxisd(-4 * M_PI / 180, Vec3::UnitX()))
            .toRotationMatrix(),
        Vec3(-0.02, 0.01, 1.45)};
    if (req.sls_images) {
      const StereoRenderer slsr(sls, stationBackground(0.45), nominal, ropt);
      const std::vector<Object> objs = {panelObject(panel, sls_right_pose)};
      for (View v : {View::Left, View::Right}) {
        const RenderedView rv = slsr.view(v).render(objs, nominal, {});
        if (auto s = saveView(tmp + "/sls/" + frameFileName(0, v),
                              finishImage(rv.radiance, p.blur_sigma, p.noise_sigma,
                                          hashKey(seed, kStageSls, 0, static_cast<uint64_t>(v))));
            !s)
          return s.error();
      }
    }
    // Truth in the SLS left frame (the frame the upstream detector reports in).
    const RigidTransform panel_to_sls_left = sls.right_to_left * sls_right_pose;
    const TruthPose in_right = truthPose(sls, panel, sls_right_pose);
    truth.sls = in_right;
    truth.sls.panel_pose = panel_to_sls_left;
    truth.sls.mf_3d = panel_to_sls_left.applyAll(panel.mf);
    truth.sls_left_to_camR = truth.init.panel_pose * panel_to_sls_left.inverse();
    Clicks sls_clicks{"000000_L.png", {}};
    for (const auto& x : truth.sls.mf_left)
      sls_clicks.points.push_back(x + Vec2(click_rng.uniform(-3, 3), click_rng.uniform(-3, 3)));
    if (auto s = writeClicks(tmp + "/sls/mf_clicks.json", sls_clicks); !s) return s.error();
    std::vector<Defect> defects;
    for (size_t d = 0; d < panel.defects.size(); ++d)
      defects.push_back({static_cast<int>(d), panel_to_sls_left.applyAll(panel.defects[d])});
    if (auto s = writeDefects(tmp + "/sls/defects.json", defects); !s) return s.error();
  }

  StationInfo info;
  info.scenario = req.scenario;
  info.seed = req.seed;
  info.created_by = std::string("panelmark sim ") + PANELMARK_VERSION;
  info.panel_type = p.panel_type;
  info.mf_count = static_cast<int>(panel.mf.cols());
  info.fps = p.fps;
  info.frame_count = frames;
  info.init_count = 1;
  info.background_count = kBackgroundFrames;
  info.image_width = rig.right.width;
  info.image_height = rig.right.height;
  info.arrival_camera = "left";
  info.parameters = parameterMap(p);
  if (auto s = writeStationInfo(tmp, info); !s) return s.error();
  if (auto s = writeFrameList(tmp, entries); !s) return s.error();
  if (auto s = writeTruth(tmp, truth); !s) return s.error();

  if (fs::exists(out, ec)) fs::remove(out, ec);  // an empty folder (checked above)
  fs::rename(tmp, out, ec);
  if (ec) return makeError(req.out_dir + ": cannot move the finished dataset into place (" + ec.message() + ")");
  cleanup.keep = true;

  summary.out_dir = req.out_dir;
  summary.parameters = p;
  summary.frame_count = frames;
  summary.mf_count = info.mf_count;
  summary.duration_s = duration;
  summary.init_t = truth.init_t;
  summary.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace pm::sim
