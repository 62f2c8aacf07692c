#pragma once
// Shared by the tests that run the estimator on `panelmark sim` renders: the binary, a render
// cached per process (or in PANELMARK_SIM_DIR), and the set-up of a rendered dataset.

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "engine/dataset/dataset.h"
#include "engine/tracking/setup_controller.h"

namespace pm::test {

inline std::string panelmarkBinary() {
  const char* bin = std::getenv("PANELMARK_BIN");
  return (bin ? std::string(bin) : std::string("build/bin")) + "/panelmark";
}

// Renders `scenario` with `sim_args` (e.g. "--set panel.yaw_deg=15") into <cache>/<label>_f<frames>
// once; the cache is a per-process temporary folder named after `tag`, or PANELMARK_SIM_DIR
// (opt-in, for iterating on the estimator; re-render after any simulator change). Empty string
// when the simulator fails. PANELMARK_SIM_SEED=N renders with another noise seed.
inline std::string renderSim(const std::string& tag, const std::string& label, const std::string& scenario,
                             const std::string& sim_args, int frames) {
  namespace fs = std::filesystem;
  const char* keep = std::getenv("PANELMARK_SIM_DIR");
  const fs::path dir = (keep ? fs::path(keep) : fs::temp_directory_path() / (tag + "_" + std::to_string(::getpid()))) /
                       (label + "_f" + std::to_string(frames));
  if (fs::exists(dir / "station.json")) return dir.string();
  fs::create_directories(dir.parent_path());
  const char* seed = std::getenv("PANELMARK_SIM_SEED");
  const std::string cmd = panelmarkBinary() + " sim --scenario " + scenario + " --quiet" +
                          (seed ? std::string(" --seed ") + seed : std::string()) + " --frames " +
                          std::to_string(frames) + " " + sim_args + " --out " + dir.string() + " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return {};
  return dir.string();
}

// The panel-type set-up on a dataset's init frames and clicks, with `options`.
inline Expected<SetupReport> setupReportFromDataset(const Dataset& ds, const SetupOptions& options = {}) {
  SetupInput in;
  in.panel_type = ds.station.panel_type;
  in.clicks = ds.init_clicks.points;
  auto il = ds.loadInitFrame(0, View::Left), ir = ds.loadInitFrame(0, View::Right);
  auto bl = ds.loadBackground(0, View::Left), br = ds.loadBackground(0, View::Right);
  if (!il || !ir || !bl || !br) return makeError("dataset frames missing");
  in.init_left = *il;
  in.init_right = *ir;
  in.background_left = *bl;
  in.background_right = *br;
  return runSetup(in, ds.sspme, options);
}

inline Expected<InitializationData> setupFromDataset(const Dataset& ds) {
  auto r = setupReportFromDataset(ds);
  if (!r) return r.error();
  return r->data;
}

}  // namespace pm::test
