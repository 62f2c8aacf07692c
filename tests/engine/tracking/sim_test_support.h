#pragma once
// Shared by the tests that run the estimator on `panelmark sim` renders: the binary, a render
// cached per process (or in PANELMARK_SIM_DIR), and the set-up of a rendered dataset.

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "engine/dataset/dataset.h"
#include "engine/tracking/setup_controller.h"
#include "tests/engine/sim/render_cache.h"

namespace pm::test {

inline std::string panelmarkBinary() {
  const char* bin = std::getenv("PANELMARK_BIN");
  return (bin ? std::string(bin) : std::string("build/bin")) + "/panelmark";
}

// Renders `scenario` with `sim_args` (e.g. "--set panel.yaw_deg=15") and --no-sls (no test of
// the estimator reads the SLS images) once per build, shared by every test process
// (render_cache.h; `tag`, the name of the former per-process folder, is unused). PANELMARK_SIM_DIR=DIR renders into
// DIR/<label>_f<frames> instead (opt-in, for iterating on the estimator; re-render after any
// simulator change). Empty string when the simulator fails. PANELMARK_SIM_SEED=N renders with
// another noise seed; `frames` 0 is the whole travel; `fixed_seed` > 0 renders with that seed whatever PANELMARK_SIM_SEED says.
inline std::string renderSim([[maybe_unused]] const std::string& tag, const std::string& label, const std::string& scenario,
                             const std::string& sim_args, int frames, int fixed_seed = 0) {
  namespace fs = std::filesystem;
  const char* env_seed = std::getenv("PANELMARK_SIM_SEED");
  const std::string seed = fixed_seed > 0 ? std::to_string(fixed_seed) : env_seed ? std::string(env_seed) : "";
  const std::string args = " sim --scenario " + scenario + " --quiet --no-sls" +
                           (seed.empty() ? std::string() : " --seed " + seed) +
                           (frames > 0 ? " --frames " + std::to_string(frames) : std::string()) + " " + sim_args;
  const auto render = [&](const std::string& dir) {
    return std::system((panelmarkBinary() + args + " --out " + dir + " > /dev/null 2>&1").c_str()) == 0;
  };
  if (const char* keep = std::getenv("PANELMARK_SIM_DIR")) {
    const fs::path dir = fs::path(keep) / (label + (fixed_seed > 0 ? "_s" + seed : "") + "_f" + std::to_string(frames));
    if (fs::exists(dir / "station.json")) return dir.string();
    fs::create_directories(dir.parent_path());
    return render(dir.string()) ? dir.string() : std::string();
  }
  return sharedRender(renderCacheRoot(panelmarkBinary()) / renderKey(label + "_f" + std::to_string(frames), args),
                      render);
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
