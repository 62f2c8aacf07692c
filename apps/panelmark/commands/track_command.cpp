// panelmark track: detection -> re-initialization -> tracking over a dataset's frames, stored as
// a run in the station store (frames and supervision events via the batching RunRecorder).

#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "db/run_recorder.h"
#include "db/store.h"
#include "engine/tracking/initialization_folder.h"
#include "engine/tracking/track_pipeline.h"
#include "engine/tracking/tracking_options_json.h"

namespace pm::cli {
namespace {

std::vector<double> flat(const std::vector<Vec2>& p) {
  std::vector<double> out;
  for (const Vec2& v : p) out.insert(out.end(), {v.x(), v.y()});
  return out;
}

std::vector<double> flat(const Points3& p) {
  std::vector<double> out;
  for (long i = 0; i < p.cols(); ++i) out.insert(out.end(), {p(0, i), p(1, i), p(2, i)});
  return out;
}

db::Pose12 pose12(const RigidTransform& t) {
  db::Pose12 p{};
  for (int k = 0; k < 9; ++k) p[size_t(k)] = t.R(k / 3, k % 3);
  for (int k = 0; k < 3; ++k) p[size_t(9 + k)] = t.t(k);
  return p;
}

int runTrack(const Args& a) {
  auto store = db::Store::open(a.get("store"), db::OpenMode::ReadWrite);
  if (!store) return fail(store.message());
  const std::string name = a.get("panel-type");
  auto rec = store->panelType(name);
  if (!rec) return fail(rec.message());
  if (!*rec) return fail("unknown panel type '" + name + "' in store '" + a.get("store") +
                         "' (run `panelmark setup` first)");
  auto folder = readInitializationFolder(store->resolve((*rec)->init_folder));
  if (!folder) return fail(folder.message());
  auto ds = openDataset(a.get("dataset"));
  if (!ds) return fail(ds.message());

  TrackPipelineOptions options;
  options.detection = folder->config.detection;
  options.reinitialization = folder->config.reinitialization;
  auto tracking = trackingOptionsFromJson(folder->config.tracking_json,
                                          "panel type '" + name + "' tracking options");
  if (!tracking) return fail(tracking.message());
  options.tracking = *tracking;
  if (a.has("tracking-options")) {
    std::ifstream in(a.get("tracking-options"));
    if (!in) return fail("cannot read tracking options file '" + a.get("tracking-options") + "'");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto o = trackingOptionsFromJson(text, a.get("tracking-options"));
    if (!o) return fail(o.message());
    options.tracking = *o;
  }
  if (a.has("no-supervision")) options.tracking.supervision = false;
  if (a.has("start-frame")) {
    auto n = a.integer("start-frame");
    if (!n || *n < 0) return usageError("panelmark track", "--start-frame must be a frame index >= 0");
    options.start_frame = int(*n);
  }

  db::RunRecord run;
  run.panel_type_id = (*rec)->id;
  run.source_dataset = ds->dir;
  if (auto calib = store->activeCalibration(db::kCalibStereo); calib && *calib)
    run.calibration_ids.push_back((*calib)->id);
  auto run_id = store->beginRun(run);
  if (!run_id) return fail(run_id.message());
  auto recorder = db::RunRecorder::open(store->dir(), *run_id);
  if (!recorder) {
    (void)store->finishRun(*run_id, db::kRunFailed, "{}");
    return fail(recorder.message());
  }
  auto sink = [&](const TrackFrameResult& f) -> Status {
    db::FrameRecord fr;
    fr.index = f.index;
    fr.t = f.t;
    fr.state = f.state;
    fr.mf_left = flat(f.mf_left);
    fr.mf_right = flat(f.mf_right);
    fr.mf_3d = flat(f.mf_3d);
    fr.motion = pose12(f.motion);
    fr.pose = pose12(f.pose);
    std::vector<db::EventRecord> events;
    for (const SupervisionEvent& e : f.events) {
      db::EventRecord er;
      er.frame_index = f.index;
      er.kind = e.kind;
      er.view.assign(1, e.view == View::Left ? 'L' : 'R');
      if (e.mf >= 0) er.mf = e.mf;
      er.detail = e.detail;
      events.push_back(std::move(er));
    }
    return (*recorder)->add(std::move(fr), std::move(events));
  };
  auto result = runTrackPipeline(*ds, folder->data, options, sink);
  const Status closed = (*recorder)->close();
  if (!result || !closed) {
    (void)store->finishRun(*run_id, db::kRunFailed, "{}");
    return fail(!result ? result.message() : closed.message());
  }
  result->run_id = *run_id;
  int tracked = 0, skipped = 0, events = 0;
  for (const auto& f : result->frames) {
    tracked += f.state == kStateTracking;
    skipped += f.state == kStateSkipped;
    events += int(f.events.size());
  }
  nlohmann::json summary = {{"frames", result->frames.size()}, {"tracked", tracked},
                            {"skipped", skipped}, {"events", events},
                            {"supervision", options.tracking.supervision},
                            {"detected_frame", result->detected_frame ? nlohmann::json(*result->detected_frame)
                                                                      : nlohmann::json(nullptr)}};
  if (auto s = store->finishRun(*run_id, db::kRunCompleted, summary.dump()); !s) return fail(s.message());
  if (a.has("json"))
    if (auto s = writeTrackResult(*result, a.get("json")); !s) return fail(s.message());
  std::cout << "run " << *run_id << ": " << result->frames.size() << " frames, detected at "
            << (result->detected_frame ? std::to_string(*result->detected_frame) : "none") << ", "
            << tracked << " tracked, " << skipped << " skipped, " << events << " events"
            << (options.tracking.supervision ? "" : " (no supervision)") << "\n";
  for (const auto& f : result->frames)
    if (f.state == kStateSkipped) std::cerr << "frame " << f.index << " skipped: " << f.note << "\n";
  return kExitOk;
}

}  // namespace

Command makeTrackCommand() {
  return Command{
      .name = "track",
      .summary = "Detect, re-initialize and track a panel over a dataset; store the run.",
      .options = {{"store", "DIR", "station store folder", false, true},
                  {"panel-type", "NAME", "panel type set up in the store", false, true},
                  {"dataset", "DIR", "dataset folder (frames/, calib/)", false, true},
                  {"no-supervision", "", "plain pyramidal LK (no coarse/fine supervision)"},
                  {"tracking-options", "FILE", "tracking options JSON (default: the panel type's)"},
                  {"start-frame", "N", "diagnostic: skip detection, re-initialize at frame N"},
                  {"json", "FILE", "write the tracking result (docs/formats.md)"}},
      .details = "Frames that are missing, unreadable or of the wrong size are logged and skipped.",
      .run = runTrack};
}

}  // namespace pm::cli
