#pragma once
// The station simulator: renders one scenario into a dataset folder (docs/dataset.md) with its
// ground truth. The folder appears atomically: everything is written into DIR.tmp-<pid> and
// renamed to DIR at the end, so an interrupted render never leaves a complete-looking dataset.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/expected.h"
#include "engine/sim/scenario.h"

namespace pm::sim {

struct SimulationRequest {
  std::string scenario;                // a scenarioNames() entry
  std::string out_dir;                 // must not exist, or be an empty folder
  unsigned seed = 1;
  int frames = 0;                      // 0 = the whole 54 cm of travel at the scenario's fps
  // The first `start` camera triggers are not rendered: frame j of the dataset is frame start + j
  // of the same render from trigger 0 (same pose, time, noise and occluders; byte-identical
  // images), except that frame 0's truth motion is the identity. For a test that needs only a
  // late frame (re-initialization at the init pose, trigger 10 at 0.5 Hz). Not with frames.faults.
  int start = 0;
  double fps = 0;                      // 0 = the scenario's (after --set)
  std::vector<std::pair<std::string, std::string>> settings;  // --set key=value, in order
  int threads = 2;                     // rendering threads; the output does not depend on it
  // The SLS station's two 1392x1040 images (sls/000000_{L,R}.png) are ~60% of a short render
  // (1-12 frames). false: they are not rendered; the rest of sls/ (clicks, defects) and
  // truth/sls.json are written as always, so a dataset for set-up, detection or tracking is
  // complete without them (tests render this way).
  bool sls_images = true;
  std::function<void(const std::string&)> progress;          // one line per stage, may be empty
};

struct SimulationSummary {
  std::string out_dir;
  ScenarioParameters parameters;
  int frame_count = 0;
  int mf_count = 0;
  double duration_s = 0;               // time span of the sequence
  double init_t = 0;                   // when the conveyor passes the init position
  int occluded_mf_views = 0;           // (frame, view, MF) triples not visible
  int total_mf_views = 0;
  double render_seconds = 0;           // wall-clock
};

// Parameters after the preset, --set and --fps, validated (errors name the key).
Expected<ScenarioParameters> resolveParameters(const SimulationRequest& request);

Expected<SimulationSummary> simulateDataset(const SimulationRequest& request);

}  // namespace pm::sim
