#include "apps/station/setup_session.h"

#include <chrono>
#include <filesystem>
#include <regex>

#include "db/store.h"
#include "engine/dataset/dataset.h"
#include "engine/geometry/rig_file.h"
#include "engine/tracking/initialization_folder.h"
#include "engine/tracking/start_noise_estimate.h"

namespace pm::station {

bool isValidPanelTypeName(const std::string& name) {
  static const std::regex kName("[A-Za-z0-9][A-Za-z0-9_.-]{0,63}");
  return std::regex_match(name, kName);
}

Expected<SetupSessionSummary> runSetupSession(const SetupSessionRequest& req) {
  namespace fs = std::filesystem;
  if (!isValidPanelTypeName(req.panel_type))
    return makeError("panel type name '" + req.panel_type +
                     "': use letters, digits, '_', '.', '-' (at most 64, starting with a letter or digit)");
  auto ds = openDataset(req.dataset_dir);
  if (!ds) return ds.error();
  SetupInput in;
  in.panel_type = req.panel_type;
  in.clicks = req.clicks ? *req.clicks : ds->init_clicks.points;
  struct Load { cv::Mat* out; bool init; View view; };
  for (const Load& l : {Load{&in.init_left, true, View::Left}, Load{&in.init_right, true, View::Right},
                        Load{&in.background_left, false, View::Left},
                        Load{&in.background_right, false, View::Right}}) {
    auto m = l.init ? ds->loadInitFrame(0, l.view) : ds->loadBackground(0, l.view);
    if (!m) return m.error();
    *l.out = *m;
  }

  db::StoreOptions store_options;
  store_options.user = req.user;
  auto store = db::Store::open(req.store_dir, db::OpenMode::Create, store_options);
  if (!store) return store.error();
  SetupSessionSummary summary;
  // The station's active stereo calibration is what the set-up triangulates with; a recording
  // made before any calibration was stored uses its own calib/sspme.yml.
  StereoRig rig = ds->sspme;
  auto active = store->activeCalibration(db::kCalibStereo);
  if (!active) return active.error();
  if (active->has_value()) {
    auto r = readRigFile(store->resolve((*active)->file));
    if (!r) return makeError("active stereo calibration #" + std::to_string((*active)->id) + ": " + r.message());
    rig = std::move(*r);
    summary.used_store_calibration = true;
  }
  auto report = runSetup(in, rig, req.config.setup);
  if (!report) return makeError(req.dataset_dir + ": " + report.message());
  // Stored with the folder: every track run of this set-up adds it to its start noise.
  report->data.setup_reinit_offset = measureSetupReinitOffset(report->data, rig, req.config.reinitialization);

  // A new folder per set-up: the panel type switches to it in one database transaction, and the
  // old folder is removed only afterwards, so a failure at any step keeps the old panel type whole.
  auto previous = store->panelType(req.panel_type);
  if (!previous) return previous.error();
  const auto stamp = std::chrono::duration_cast<std::chrono::milliseconds>(
                         std::chrono::system_clock::now().time_since_epoch()).count();
  const std::string rel = "panel_types/" + req.panel_type + "." + std::to_string(stamp);
  const std::string dir = store->resolve(rel);
  if (auto s = writeInitializationFolder(dir, report->data, req.config); !s) return s.error();
  db::PanelTypeRecord rec;
  rec.name = req.panel_type;
  rec.init_folder = rel;
  rec.mf_count = report->data.mfCount();
  rec.options_json = panelTypeConfigToJson(req.config, -1);
  auto id = store->upsertPanelType(rec);
  if (!id) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    return id.error();
  }
  // Only folders the store made itself are removed (an imported path elsewhere is left alone).
  if (previous->has_value()) {
    const std::string& old = (*previous)->init_folder;
    std::error_code ec;
    if (old.rfind("panel_types/", 0) == 0 && old != rel) fs::remove_all(store->resolve(old), ec);
  }
  summary.report = std::move(*report);
  summary.panel_type_id = *id;
  summary.init_folder = dir;
  return summary;
}

}  // namespace pm::station
