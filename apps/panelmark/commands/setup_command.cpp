// panelmark setup: panel-type set-up (thesis 4.2.1, 4.2.3, 4.2.4, 5.4.3.1) from a dataset's
// init/ and background/ frames and the engineer's clicks; writes the initialization folder into
// the station store and records the panel type. The work is the station's set-up controller
// (apps/station/setup_session.h), the same one the GUI calls.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "apps/station/setup_session.h"
#include "engine/dataset/dataset.h"
#include "engine/dataset/json_io.h"

namespace pm::cli {
namespace {

nlohmann::json pixels(const std::vector<Vec2>& p) {
  auto j = nlohmann::json::array();
  for (const auto& x : p) j.push_back({x.x(), x.y()});
  return j;
}

// The set-up's figure for the start noise of every track run (start_noise_estimate.h).
std::string reinitOffsetLine(const std::optional<SetupReinitOffset>& o) {
  if (!o) return "not measured";
  if (!o->failure.empty()) return o->failure;
  std::ostringstream s;
  s << o->mfs << " MFs " << o->view_px << " px RMS per view axis from the set-up's (disparity " << o->disparity_px
    << " px)";
  return s.str();
}

int runSetupCommand(const Args& a) {
  const std::string path = "panelmark setup";
  station::SetupSessionRequest req;
  req.store_dir = a.get("store");
  req.dataset_dir = a.get("dataset");
  req.panel_type = a.get("panel-type");
  if (!station::isValidPanelTypeName(req.panel_type))
    return usageError(path, "--panel-type '" + req.panel_type + "': use letters, digits, '_', '.', '-' (max 64)");
  if (a.has("clicks")) {
    const std::string file = a.get("clicks");
    if (!std::filesystem::exists(file)) return fail(file + ": clicks file not found");
    auto j = dataset_json::readJson(file, "panelmark-clicks");
    if (!j) return fail(j.message());
    if (!j->contains("clicks")) return fail(file + ": no 'clicks' array");
    auto p = dataset_json::pixelsFromJson((*j)["clicks"], file + " clicks");
    if (!p) return fail(p.message());
    req.clicks = *p;
  }
  if (a.has("options")) {
    const std::string file = a.get("options");
    std::ifstream f(file);
    if (!f) return fail(file + ": options file not found or unreadable");
    std::stringstream s;
    s << f.rdbuf();
    auto c = panelTypeConfigFromJson(s.str(), file);
    if (!c) return fail(c.message());
    req.config = *c;
  }
  auto summary = station::runSetupSession(req);
  if (!summary) return fail(summary.message());
  const SetupReport& rep = summary->report;

  int refined_l = 0, refined_r = 0;
  for (bool b : rep.refined_left) refined_l += b;
  for (bool b : rep.refined_right) refined_r += b;
  std::cout << "panel type '" << req.panel_type << "' (id " << summary->panel_type_id << "): "
            << rep.data.mfCount() << " MFs, " << refined_l << " refined in CamL, " << refined_r
            << " in CamR, " << rep.events.size() << " supervision events; max epipolar distance before Sampson "
            << rep.max_epipolar_before_px << " px\n"
            << "initialization folder: " << summary->init_folder << "\n"
            << "re-initialization at the set-up pose: " << reinitOffsetLine(rep.data.setup_reinit_offset) << "\n"
            << "stereo calibration: "
            << (summary->used_store_calibration ? "the store's active one" : "the dataset's calib/sspme.yml") << "\n";
  if (a.has("json")) {
    nlohmann::json j;
    j["panel_type"] = req.panel_type;
    j["panel_type_id"] = summary->panel_type_id;
    j["init_folder"] = summary->init_folder;
    j["mf_count"] = rep.data.mfCount();
    j["mf_left"] = pixels(rep.data.mf_left);
    j["mf_right"] = pixels(rep.data.mf_right);
    auto xyz = nlohmann::json::array();
    for (Eigen::Index i = 0; i < rep.data.mf_3d.cols(); ++i) xyz.push_back(toJson(Vec3(rep.data.mf_3d.col(i))));
    j["mf_3d"] = xyz;
    j["refined_left"] = rep.refined_left;
    j["refined_right"] = rep.refined_right;
    j["max_epipolar_before_px"] = rep.max_epipolar_before_px;
    j["used_store_calibration"] = summary->used_store_calibration;
    if (const auto& o = rep.data.setup_reinit_offset; o && o->failure.empty())
      j["setup_reinit_offset"] = {{"view_px", o->view_px}, {"disparity_px", o->disparity_px}, {"mfs", o->mfs}};
    else if (o)
      j["setup_reinit_offset"] = {{"failure", o->failure}};
    // setup_quality.h: the measured noise and the MFs the noise leaves weakly determined.
    const SetupQuality& q = rep.quality;
    auto finite = [](const std::vector<double>& v) {
      auto a = nlohmann::json::array();
      for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
      return a;
    };
    j["quality"] = {{"noise_left_grey", q.noise_left_grey},
                    {"noise_right_grey", q.noise_right_grey},
                    {"noise_warning", q.noise_warning},
                    {"view_sigma_left_px", finite(q.view_sigma_left_px)},
                    {"view_sigma_right_px", finite(q.view_sigma_right_px)},
                    {"depth_sigma_mm", finite(q.depth_sigma_mm)},
                    {"weak", q.weak},
                    {"blur_sigma_px", q.blur_sigma_px ? nlohmann::json(*q.blur_sigma_px) : nlohmann::json(nullptr)}};
    auto ev = nlohmann::json::array();
    for (const auto& e : rep.events) ev.push_back({{"kind", e.kind}, {"view", viewName(e.view)}, {"mf", e.mf}, {"detail", e.detail}});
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
                  {"clicks", "FILE", "approximate MF clicks (panelmark-clicks JSON) [default: the dataset's init/mf_clicks.json]"},
                  {"options", "FILE", "panel type options JSON: setup/detection/reinitialization/tracking keys (docs/panel-type-options.md)"},
                  {"json", "FILE", "write the set-up result (MFs, 3D, events) as JSON (docs/formats.md)"}},
      .details = "Writes a new <store>/panel_types/NAME.<ms since 1970>/ and switches the panel type to it in one\n"
                 "transaction; a failed set-up leaves an existing panel type untouched. Uses the store's\n"
                 "active stereo calibration when there is one, else the dataset's calib/sspme.yml.",
      .run = runSetupCommand};
}

}  // namespace pm::cli
