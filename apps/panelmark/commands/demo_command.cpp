// panelmark demo: a headless walk through the geometry core on the embedded default station,
// then the station simulator renders `door-all` into the demo folder, the panel type is set up
// in a demo store, the recording is tracked and scored against its ground truth; with --gui the
// station window then replays the run live (./panelmark.sh demo passes --gui when a display is
// available).

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>

#include "apps/panelmark/commands/commands.h"
#include "apps/station/setup_session.h"
#include "apps/station/track_session.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/evaluation.h"
#include "engine/geometry/epipolar.h"
#include "engine/geometry/error_measures.h"
#include "engine/geometry/rig_file.h"
#include "engine/geometry/rigid_motion.h"
#include "engine/geometry/triangulation.h"
#include "engine/sim/station_simulator.h"
#include "engine/station/default_rigs.h"

namespace pm::cli {
namespace {

int runDemo(const Args& a) {
  namespace fs = std::filesystem;
  const fs::path out = a.has("out") ? fs::path(a.get("out"))
                                    : fs::temp_directory_path() / "panelmark-demo";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return fail("demo folder '" + out.string() + "': " + ec.message());
  const std::string rig_path = (out / "sspme.yml").string();
  if (auto s = writeRigFile(defaultSspmeRig(), rig_path); !s) return fail(s.message());
  auto rig = readRigFile(rig_path);
  if (!rig) return fail(rig.message());
  std::cout << "station rig: " << rig_path << " (baseline " << rig->baseline() * 100 << " cm)\n";

  // Ten window-frame corners of a door 3.1 m away, seen with 0.3 px of noise.
  auto seed = a.integer("seed");
  if (!seed) return usageError("panelmark demo", seed.message());
  std::mt19937 rng(static_cast<unsigned>(*seed));
  std::normal_distribution<double> noise(0.0, 0.3);
  Points3 truth(3, 10);
  for (int i = 0; i < 10; ++i)
    truth.col(i) = Vec3(-0.45 + 0.1 * i, (i % 2 ? -0.25 : 0.2) + 0.02 * i, 3.1 + 0.01 * (i % 3));
  const RigidTransform motion{Eigen::AngleAxisd(0.02, Vec3::UnitY()).toRotationMatrix(),
                              Vec3(0.011, 0.0, 0.001)};
  const Mat3 F = rig->fundamental();
  Points3 before(3, 10), after(3, 10);
  for (int frame = 0; frame < 2; ++frame) {
    const Points3 X = frame == 0 ? truth : motion.applyAll(truth);
    for (int i = 0; i < 10; ++i) {
      Vec2 xl = rig->left.projectIdeal(rig->right_to_left.apply(X.col(i))) + Vec2(noise(rng), noise(rng));
      Vec2 xr = rig->right.projectIdeal(X.col(i)) + Vec2(noise(rng), noise(rng));
      sampsonCorrect(F, xl, xr, 2);
      auto P = triangulateLinear(*rig, xl, xr);
      if (!P) return fail(P.message());
      (frame == 0 ? before : after).col(i) = *P;
    }
  }
  const auto e3d = axisErrors<3>(before, truth);
  auto est = estimateRigidArun(before, after);
  if (!est) return fail(est.message());
  std::cout << "triangulated 10 MFs: RMSE X/Y/Z = " << e3d.rmse.x() * 1e3 << " / "
            << e3d.rmse.y() * 1e3 << " / " << e3d.rmse.z() * 1e3 << " mm\n"
            << "motion by Arun: MFs moved by the estimate lie "
            << axisErrors<3>(est->applyAll(truth), motion.applyAll(truth)).rmse_norm * 1e3
            << " mm RMS from their true positions, rotation error "
            << rotationAngle(est->R * motion.R.transpose()) * 180 / M_PI << " deg\n";

  // The simulated station: everything at once (rotated arrival, curve, robot, people, lighting).
  auto frames = a.integer("frames");
  if (!frames || *frames < 1) return usageError("panelmark demo", frames ? "--frames must be >= 1" : frames.message());
  sim::SimulationRequest req;
  req.scenario = "door-all";
  req.out_dir = (out / "door-all").string();
  req.seed = static_cast<unsigned>(*seed);
  req.frames = static_cast<int>(*frames);
  fs::remove_all(req.out_dir, ec);  // the demo folder is the demo's own scratch space
  req.progress = [](const std::string& s) { std::cerr << "sim: " << s << "\n"; };
  auto sum = sim::simulateDataset(req);
  if (!sum) return fail(sum.message());
  const auto& p = sum->parameters;
  std::cout << "simulated station: rendered " << sum->frame_count << " stereo frame pairs of scenario door-all ("
            << p.panel_type << " with " << sum->mf_count << " MFs, " << p.fps << " Hz, " << sum->duration_s
            << " s) into " << sum->out_dir << " in " << sum->render_seconds << " s; the panel rides the conveyor "
            << p.speed_cm_s << " cm/s along CamR's +X on a sled turned " << p.angle_deg << " deg with a "
            << p.curve_deg << " deg curve, arriving " << p.yaw_deg << " deg and " << p.offset_z_cm
            << " cm off its initialization pose (which the conveyor passes at t = " << sum->init_t
            << " s); the robot arm and " << p.people << " people hide " << sum->occluded_mf_views << " of "
            << sum->total_mf_views << " MF views, the light dims by up to " << 35 * p.lighting_change
            << " % while a lamp sweeps the panel, part of the panel darkens, and one frame is dropped and one "
               "repeated. Ground truth is in truth/ (docs/dataset.md).\n";

  // The estimator on that recording: set-up from the init frames and clicks, then detection,
  // re-initialization and supervised tracking, recorded in a demo store and scored.
  const std::string store = (out / "store").string();
  fs::remove_all(store, ec);
  station::SetupSessionRequest setup;
  setup.store_dir = store;
  setup.dataset_dir = sum->out_dir;
  setup.panel_type = p.panel_type;
  auto set = station::runSetupSession(setup);
  if (!set) return fail("demo set-up: " + set.message());
  station::TrackSessionRequest track;
  track.store_dir = store;
  track.dataset_dir = sum->out_dir;
  track.panel_type = p.panel_type;
  auto run = station::runTrackSession(track);
  if (!run) return fail("demo tracking: " + run.message());
  std::cout << "estimator: panel type '" << p.panel_type << "' set up in " << store << " ("
            << set->report.data.mfCount() << " MFs); run " << run->run_id << " "
            << run->status << ", " << run->frames_processed << " frames, panel detected at frame "
            << (run->result.detected_frame ? std::to_string(*run->result.detected_frame) : "none");
  auto ground_truth = openTruth(sum->out_dir);
  if (ground_truth) {
    auto ev = evaluateTrackResult(run->result, *ground_truth);
    if (ev)
      std::cout << "; against the ground truth: MF 2D RMSE " << ev->both.visible.rmse_norm
                << " px (visible), MF 3D RMSE X/Y/Z " << ev->mf_3d.rmse.x() * 1e3 << " / "
                << ev->mf_3d.rmse.y() * 1e3 << " / " << ev->mf_3d.rmse.z() * 1e3
                << " mm, inter-frame translation RMSE " << ev->translation.rmse_norm * 1e3 << " mm";
    else
      std::cout << "; not scored (" << ev.message() << ")";
  }
  std::cout << ".\n";

  if (a.has("gui")) {
    // The station window is installed next to this program.
    const fs::path gui = fs::read_symlink("/proc/self/exe", ec).parent_path() / "panelmark-gui";
    if (!fs::exists(gui)) return fail("--gui: " + gui.string() + " not found (build with PANELMARK_BUILD_GUI=ON)");
    std::cout << "opening the station window on the same recording (" << gui.string() << ")\n";
    std::cout.flush();
    const std::string cmd = "'" + gui.string() + "' --store '" + store + "' --dataset '" + sum->out_dir +
                            "' --panel-type '" + p.panel_type + "' --start";
    if (std::system(cmd.c_str()) != 0) return fail("the station window exited with an error");
  }
  return kExitOk;
}

}  // namespace

Command makeDemoCommand() {
  return Command{.name = "demo",
                 .summary = "Run the demonstration on the embedded default station.",
                 .options = {{"out", "DIR", "folder for the demo's files [default: $TMPDIR/panelmark-demo, else /tmp/panelmark-demo]"},
                             {"seed", "N", "random seed", false, false, "1"},
                             {"frames", "N", "frame pairs of the simulated door-all sequence", false, false, "20"},
                             {"gui", "", "then replay the run in the station window (needs a display)"}},
                 .run = runDemo};
}

}  // namespace pm::cli
