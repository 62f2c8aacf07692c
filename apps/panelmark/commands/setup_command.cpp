// panelmark setup: panel-type set-up (thesis 4.2.1, 4.2.3, 4.2.4, 5.4.3.1) from a dataset's
// init/ and background/ frames and the engineer's clicks; writes the initialization folder into
// the station store (<store>/panel_types/<name>/, atomically) and records the panel type.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "db/store.h"
#include "engine/dataset/dataset.h"
#include "engine/dataset/json_io.h"
#include "engine/tracking/initialization_folder.h"
#include "engine/tracking/setup_controller.h"

namespace pm::cli {
namespace {

nlohmann::json pixels(const std::vector<Vec2>& p) {
  auto j = nlohmann::json::array();
  for (const auto& x : p) j.push_back({x.x(), x.y()});
  return j;
}

int runSetupCommand(const Args& a) {
  const std::string path = "panelmark setup";
  const std::string name = a.get("panel-type");
  if (!std::regex_match(name, std::regex("[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")))
    return usageError(path, "--panel-type '" + name + "': use letters, digits, '_', '.', '-' (max 64)");
  auto ds = openDataset(a.get("dataset"));
  if (!ds) return fail(ds.message());

  std::vector<Vec2> clicks = ds->init_clicks.points;
  if (a.has("clicks")) {
    const std::string file = a.get("clicks");
    if (!std::filesystem::exists(file)) return fail(file + ": clicks file not found");
    auto j = dataset_json::readJson(file, "panelmark-clicks");
    if (!j) return fail(j.message());
    if (!j->contains("clicks")) return fail(file + ": no 'clicks' array");
    auto p = dataset_json::pixelsFromJson((*j)["clicks"], file + " clicks");
    if (!p) return fail(p.message());
    clicks = *p;
  }
  PanelTypeConfig config;
  if (a.has("options")) {
    const std::string file = a.get("options");
    std::ifstream f(file);
    if (!f) return fail(file + ": options file not found or unreadable");
    std::stringstream s;
    s << f.rdbuf();
    auto c = panelTypeConfigFromJson(s.str(), file);
    if (!c) return fail(c.message());
    config = *c;
  }
  SetupInput in;
  in.panel_type = name;
  in.clicks = clicks;
  struct Load { cv::Mat* out; bool init; View view; };
  for (const Load& l : {Load{&in.init_left, true, View::Left}, Load{&in.init_right, true, View::Right},
                        Load{&in.background_left, false, View::Left},
                        Load{&in.background_right, false, View::Right}}) {
    auto m = l.init ? ds->loadInitFrame(0, l.view) : ds->loadBackground(0, l.view);
    if (!m) return fail(m.message());
    *l.out = *m;
  }
  auto rep = runSetup(in, ds->sspme, config.setup);
  if (!rep) return fail(a.get("dataset") + ": " + rep.message());

  auto store = db::Store::open(a.get("store"), db::OpenMode::Create);
  if (!store) return fail(store.message());
  const std::string rel = "panel_types/" + name;
  if (auto s = writeInitializationFolder(store->resolve(rel), rep->data, config); !s) return fail(s.message());
  db::PanelTypeRecord rec;
  rec.name = name;
  rec.init_folder = rel;
  rec.mf_count = rep->data.mfCount();
  rec.options_json = panelTypeConfigToJson(config, -1);
  auto id = store->upsertPanelType(rec);
  if (!id) return fail(id.message());

  int refined_l = 0, refined_r = 0;
  for (bool b : rep->refined_left) refined_l += b;
  for (bool b : rep->refined_right) refined_r += b;
  std::cout << "panel type '" << name << "' (id " << *id << "): " << rec.mf_count << " MFs, "
            << refined_l << " refined in CamL, " << refined_r << " in CamR, "
            << rep->events.size() << " supervision events; max epipolar distance before Sampson "
            << rep->max_epipolar_before_px << " px\n"
            << "initialization folder: " << store->resolve(rel) << "\n";
  if (a.has("json")) {
    nlohmann::json j;
    j["panel_type"] = name;
    j["panel_type_id"] = *id;
    j["init_folder"] = store->resolve(rel);
    j["mf_count"] = rec.mf_count;
    j["mf_left"] = pixels(rep->data.mf_left);
    j["mf_right"] = pixels(rep->data.mf_right);
    auto xyz = nlohmann::json::array();
    for (Eigen::Index i = 0; i < rep->data.mf_3d.cols(); ++i) xyz.push_back(toJson(Vec3(rep->data.mf_3d.col(i))));
    j["mf_3d"] = xyz;
    j["refined_left"] = rep->refined_left;
    j["refined_right"] = rep->refined_right;
    j["max_epipolar_before_px"] = rep->max_epipolar_before_px;
    auto ev = nlohmann::json::array();
    for (const auto& e : rep->events) ev.push_back({{"kind", e.kind}, {"view", viewName(e.view)}, {"mf", e.mf}, {"detail", e.detail}});
    j["events"] = ev;
    if (auto s = writeJsonFile(j, a.get("json")); !s) return fail(s.message());
  }
  return kExitOk;
}

}  // namespace

Command makeSetupCommand() {
  return Command{
      .name = "setup",
      .summary = "Set up a panel type: refine the clicked MFs, match them in CamR, store the initialization folder.",
      .options = {{"store", "DIR", "station store (created if missing)", false, true},
                  {"dataset", "DIR", "dataset with init/, background/ and calib/sspme.yml", false, true},
                  {"panel-type", "NAME", "panel type name (letters, digits, _ . -)", false, true},
                  {"clicks", "FILE", "approximate MF clicks (panelmark-clicks JSON); default DIR/init/mf_clicks.json"},
                  {"options", "FILE", "panel type options JSON (setup/detection/reinitialization/tracking)"},
                  {"json", "FILE", "write the set-up result (MFs, 3D, events) as JSON"}},
      .details = "Writes <store>/panel_types/NAME/ atomically (a failed set-up leaves an existing\n"
                 "panel type untouched) and records it in the store's panel_types table.",
      .run = runSetupCommand};
}

}  // namespace pm::cli
