// panelmark sim: render a simulated station scenario into a dataset folder (docs/dataset.md,
// docs/simulator.md), or a calibration session (calib-*, engine/sim/calibration_sessions.h).

#include <iostream>

#include "apps/panelmark/commands/commands.h"
#include "engine/sim/calibration_sessions.h"
#include "engine/sim/station_simulator.h"

namespace pm::cli {
namespace {

const char* kPath = "panelmark sim";

int listScenarios() {
  for (const auto& n : sim::scenarioNames()) std::cout << n << "  " << sim::scenarioDescription(n) << "\n";
  for (const auto& n : sim::calibrationSessionNames()) std::cout << n << "  calibration session\n";
  return kExitOk;
}

int runSim(const Args& a) {
  if (a.has("list")) return listScenarios();
  if (!a.has("scenario")) return usageError(kPath, "missing --scenario NAME (see --list)");
  if (!a.has("out")) return usageError(kPath, "missing --out DIR");
  const std::string name = a.get("scenario");
  auto seed = a.integer("seed");
  if (!seed || *seed < 0) return usageError(kPath, seed ? "--seed must be >= 0" : seed.message());
  long frames = 0;
  if (a.has("frames")) {
    auto f = a.integer("frames");
    if (!f || *f < 1) return usageError(kPath, f ? "--frames must be >= 1" : f.message());
    frames = *f;
  }
  std::vector<std::pair<std::string, std::string>> settings;
  for (const auto& kv : a.getAll("set")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) return usageError(kPath, "--set " + kv + ": expected key=value");
    settings.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  const bool is_calib = name.rfind("calib-", 0) == 0;
  if (is_calib) {
    sim::CalibrationSessionRequest r;
    r.name = name;
    r.out_dir = a.get("out");
    r.seed = static_cast<unsigned>(*seed);
    r.views = static_cast<int>(frames);
    for (const auto& [k, v] : settings) r.settings[k] = v;
    bool known = false;
    for (const auto& n : sim::calibrationSessionNames()) known = known || n == name;
    if (!known) return usageError(kPath, "unknown scenario '" + name + "' (see --list)");
    if (auto s = sim::renderCalibrationSession(r); !s) return fail(s.message());
    std::cout << "wrote calibration session " << name << " to " << r.out_dir << "\n";
    return kExitOk;
  }
  sim::SimulationRequest r;
  r.scenario = name;
  r.out_dir = a.get("out");
  r.seed = static_cast<unsigned>(*seed);
  r.frames = static_cast<int>(frames);
  if (a.has("start")) {
    auto k = a.integer("start");
    if (!k || *k < 0) return usageError(kPath, k ? "--start must be >= 0" : k.message());
    r.start = static_cast<int>(*k);
  }
  if (a.has("fps")) {
    auto f = a.number("fps");
    if (!f) return usageError(kPath, f.message());
    r.fps = *f;
  }
  r.settings = settings;
  r.sls_images = !a.has("no-sls");
  // Bad scenario names, keys and values are usage errors (exit 2), found before rendering.
  if (auto p = sim::resolveParameters(r); !p) return usageError(kPath, p.message());
  if (!a.has("quiet")) r.progress = [](const std::string& s) { std::cerr << "sim: " << s << "\n"; };
  auto summary = sim::simulateDataset(r);
  if (!summary) return fail(summary.message());
  std::cout << "wrote " << summary->frame_count << " frame pairs of " << name << " (" << summary->parameters.panel_type
            << ", " << summary->mf_count << " MFs, " << summary->duration_s << " s at " << summary->parameters.fps
            << " Hz) to " << summary->out_dir << " in " << summary->render_seconds << " s\n";
  return kExitOk;
}

}  // namespace

Command makeSimCommand() {
  // The --set keys as a paragraph wrapped like the other help texts (at most ~95 columns).
  std::string keys = "Keys for --set:", line_so_far = keys;
  const auto all_keys = sim::settingKeys();
  for (size_t i = 0; i < all_keys.size(); ++i) {
    const std::string word = all_keys[i] + (i + 1 < all_keys.size() ? "," : ".");
    if (line_so_far.size() + 1 + word.size() > 95) {
      keys += "\n" + word;
      line_so_far = word;
    } else {
      keys += " " + word;
      line_so_far += " " + word;
    }
  }
  return Command{
      .name = "sim",
      .summary = "Render a simulated station scenario (or calibration session) into a dataset folder.",
      .options = {{"list", "", "list the scenarios and calibration sessions"},
                  {"scenario", "NAME", "scenario to render (see --list)"},
                  {"out", "DIR", "dataset folder to create (must not exist or be empty)"},
                  {"seed", "N", "random seed (noise, clicks, people)", false, false, "1"},
                  {"frames", "N", "number of frame pairs (calib-*: views) [default: the whole 54 cm of travel]"},
                  {"start", "K", "skip the first K camera triggers: frame 0 is trigger K (t = K / fps)"},
                  {"fps", "F", "frame rate, 0.5 .. 30 Hz [default: the scenario's]"},
                  {"set", "KEY=VALUE", "override one scenario parameter", true},
                  {"no-sls", "", "do not render the SLS images (sls/000000_{L,R}.png); truth and clicks are kept"},
                  {"quiet", "", "no progress on stderr"}},
      .details = keys + "\nSee docs/simulator.md for their meaning and ranges.",
      .run = runSim};
}

}  // namespace pm::cli
