#include "apps/station/track_session.h"

#include <cmath>
#include <memory>

#include <nlohmann/json.hpp>

#include "db/run_recorder.h"
#include "db/store.h"
#include "engine/dataset/dataset.h"
#include "engine/geometry/rig_file.h"
#include "engine/tracking/initialization_folder.h"
#include "engine/tracking/track_pipeline.h"
#include "engine/tracking/tracking_options_json.h"

namespace pm::station {
namespace {

constexpr const char* kStoppedMessage = "stopped by the operator";

std::vector<double> flatten(const std::vector<Vec2>& v) {
  std::vector<double> out;
  out.reserve(v.size() * 2);
  for (const auto& p : v) {
    out.push_back(p.x());
    out.push_back(p.y());
  }
  return out;
}

db::Pose12 pose12(const RigidTransform& T) {
  db::Pose12 p{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p[r * 3 + c] = T.R(r, c);
    p[9 + r] = T.t(r);
  }
  return p;
}

db::FrameRecord frameRecord(const TrackFrameResult& f) {
  db::FrameRecord r;
  r.index = f.index;
  r.t = f.t;
  r.state = f.state;
  r.mf_left = flatten(f.mf_left);
  r.mf_right = flatten(f.mf_right);
  r.mf_3d.assign(f.mf_3d.data(), f.mf_3d.data() + f.mf_3d.size());
  r.motion = pose12(f.motion);
  r.pose = pose12(f.pose);
  return r;
}

std::vector<db::EventRecord> eventRecords(const TrackFrameResult& f) {
  std::vector<db::EventRecord> out;
  for (const auto& e : f.events) {
    db::EventRecord r;
    r.frame_index = f.index;
    r.kind = e.kind;
    r.view = e.view == View::Left ? "L" : "R";
    if (e.mf >= 0) r.mf = e.mf;
    r.detail = e.detail;
    out.push_back(std::move(r));
  }
  if (!f.note.empty()) {
    db::EventRecord r;
    r.frame_index = f.index;
    r.kind = f.state == kStateSkipped ? "frame_skipped" : "note";
    r.detail = f.note;
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

Expected<TrackSessionSummary> runTrackSession(const TrackSessionRequest& req,
                                              const TrackObserver& observer) {
  db::StoreOptions store_options;
  store_options.user = req.user;
  auto store = db::Store::open(req.store_dir, db::OpenMode::ReadWrite, store_options);
  if (!store) return store.error();
  auto panel = store->panelType(req.panel_type);
  if (!panel) return panel.error();
  if (!panel->has_value()) {
    std::string known;
    if (auto all = store->listPanelTypes(); all)
      for (const auto& p : *all) known += (known.empty() ? "" : ", ") + p.name;
    return makeError("panel type '" + req.panel_type + "' is not in the store " + store->dir() +
                     (known.empty() ? " (it has none: run `panelmark setup` first)"
                                    : " (known: " + known + ")"));
  }
  auto init = readInitializationFolder(store->resolve((*panel)->init_folder));
  if (!init) return init.error();
  auto dataset = openDataset(req.dataset_dir);
  if (!dataset) return dataset.error();

  // The active stereo calibration of the station is what tracking uses; a dataset recorded
  // without a store calibration falls back to its own calib/sspme.yml.
  std::vector<int64_t> calibration_ids;
  auto active = store->activeCalibration(db::kCalibStereo);
  if (!active) return active.error();
  if (active->has_value()) {
    auto rig = readRigFile(store->resolve((*active)->file));
    if (!rig) return makeError("active stereo calibration #" + std::to_string((*active)->id) +
                               ": " + rig.message());
    if (rig->left.width != dataset->sspme.left.width ||
        rig->left.height != dataset->sspme.left.height)
      return makeError("active stereo calibration #" + std::to_string((*active)->id) + " is for " +
                       std::to_string(rig->left.width) + "x" + std::to_string(rig->left.height) +
                       " images, the dataset " + req.dataset_dir + " has " +
                       std::to_string(dataset->sspme.left.width) + "x" +
                       std::to_string(dataset->sspme.left.height));
    dataset->sspme = std::move(*rig);
    calibration_ids.push_back((*active)->id);
  }

  TrackPipelineOptions options;
  options.detection = init->config.detection;
  options.reinitialization = init->config.reinitialization;
  auto tracking = req.tracking_options_json.empty()
                      ? trackingOptionsFromJson(init->config.tracking_json,
                                                "panel type '" + req.panel_type + "' tracking options")
                      : trackingOptionsFromJson(req.tracking_options_json, req.tracking_options_source);
  if (!tracking) return tracking.error();
  options.tracking = *tracking;
  if (!req.supervision) options.tracking.supervision = false;
  options.start_frame = req.start_frame;

  db::RunRecord run;
  run.panel_type_id = (*panel)->id;
  run.calibration_ids = calibration_ids;
  run.source_dataset = dataset->dir;
  auto run_id = store->beginRun(run);
  if (!run_id) return run_id.error();
  auto recorder = db::RunRecorder::open(store->dir(), *run_id);
  if (!recorder) {
    (void)store->finishRun(*run_id, db::kRunFailed, nlohmann::json{{"error", recorder.message()}}.dump());
    return recorder.error();
  }

  TrackSessionSummary summary;
  summary.run_id = *run_id;
  bool stopped = false;
  std::vector<TrackFrameResult> done;  // kept for a stopped run, whose pipeline result is an error
  const int frame_count = dataset->frameCount();
  auto sink = [&](const TrackFrameResult& f, const FramePair& images) -> Status {
    if (auto s = (*recorder)->add(frameRecord(f), eventRecords(f)); !s) return s;
    ++summary.frames_processed;
    done.push_back(f);
    if (f.state == kStateSkipped) ++summary.frames_skipped;
    if (observer && !observer(f, images, frame_count)) {
      stopped = true;
      return makeError(kStoppedMessage);
    }
    return {};
  };
  auto result = runTrackPipeline(*dataset, init->data, options, sink);
  const Status closed = (*recorder)->close();
  nlohmann::json info{{"frames", summary.frames_processed},
                      {"skipped", summary.frames_skipped},
                      {"supervision", options.tracking.supervision}};
  if (!result && !stopped) {
    info["error"] = result.message();
    (void)store->finishRun(*run_id, db::kRunFailed, info.dump());
    return result.error();
  }
  if (!closed) {
    info["error"] = closed.message();
    (void)store->finishRun(*run_id, db::kRunFailed, info.dump());
    return closed.error();
  }
  if (result) {
    summary.result = std::move(*result);
  } else {  // stopped: what was processed, as the pipeline would have returned it
    summary.result.dataset = dataset->dir;
    summary.result.panel_type = req.panel_type;
    summary.result.supervision = options.tracking.supervision;
    summary.result.mf_count = init->data.mfCount();
    summary.result.frames = std::move(done);
    for (const auto& f : summary.result.frames)
      if (f.state == kStateReinit && !summary.result.detected_frame) summary.result.detected_frame = f.index;
  }
  int tracked = 0, events = 0;
  for (const auto& f : summary.result.frames) {
    tracked += f.state == kStateTracking;
    events += static_cast<int>(f.events.size());
  }
  info["tracked"] = tracked;
  info["events"] = events;
  info["detected_frame"] = summary.result.detected_frame ? nlohmann::json(*summary.result.detected_frame)
                                                         : nlohmann::json(nullptr);
  summary.result.run_id = *run_id;
  summary.status = stopped ? db::kRunAborted : db::kRunCompleted;
  if (auto s = store->finishRun(*run_id, summary.status, info.dump()); !s) return s.error();
  return summary;
}

}  // namespace pm::station
