// panelmark detectors: the feature-detector comparison of thesis 4.3.2 (success percentage P_s
// of Harris, Harris with Noble's measure, Shi-Tomasi, FAST and SIFT on the MFs of a sequence).
// The MF positions and occlusions per frame come from the dataset's truth/ (the thesis used its
// tracker's ROI and an SSD occlusion test in their place).

#include <cstdio>
#include <iostream>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/detector_comparison.h"

namespace pm::cli {
namespace {

int runDetectors(const Args& a) {
  const std::string dir = a.get("dataset");
  const std::string view_name = a.get("view");
  if (view_name != "left" && view_name != "right")
    return usageError("panelmark detectors", "--view must be left or right, not '" + view_name + "'");
  const View view = view_name == "left" ? View::Left : View::Right;
  auto ds = openDataset(dir);
  if (!ds) return fail(ds.message());
  auto truth = openTruth(dir);
  if (!truth) return fail(dir + ": the comparison needs the MF positions of every frame from truth/: " + truth.message());
  std::vector<ComparisonFrame> frames;
  int skipped = 0;
  for (const auto& t : truth->frames) {
    auto img = ds->loadFrame(t.index, view);
    if (!img) { std::cerr << "skipped frame " << t.index << ": " << img.message() << "\n"; ++skipped; continue; }
    frames.push_back({*img, view == View::Left ? t.pose.mf_left : t.pose.mf_right,
                      view == View::Left ? t.visible_left : t.visible_right});
  }
  const auto scores = compareDetectors(frames);
  std::printf("%-14s %8s %10s %8s %12s\n", "detector", "P_s[%]", "detected", "of", "keypoints/ROI");
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : scores) {
    std::printf("%-14s %8.2f %10ld %8ld %12.1f\n", featureDetectorName(s.detector), s.success_percentage,
                s.detected, s.detectable, s.mean_keypoints);
    list.push_back({{"detector", featureDetectorName(s.detector)}, {"success_percentage", s.success_percentage},
                    {"detected", s.detected}, {"detectable", s.detectable}, {"frames", s.frames},
                    {"mean_keypoints", s.mean_keypoints}});
  }
  if (a.has("json")) {
    nlohmann::json j{{"dataset", dir}, {"view", view_name}, {"frames", frames.size()},
                     {"skipped_frames", skipped}, {"neighbourhood_px", 5}, {"detectors", list}};
    if (auto s = writeJsonFile(j, a.get("json")); !s) return fail(s.message());
  }
  return kExitOk;
}

}  // namespace

Command makeDetectorsCommand() {
  return Command{
      .name = "detectors",
      .summary = "Compare feature detectors on the MFs of a sequence (success percentage, thesis 4.3.2).",
      .options = {{"dataset", "DIR", "simulated dataset (needs truth/)", false, true},
                  {"view", "NAME", "left or right", false, false, "left"},
                  {"json", "FILE", "write P_s per detector as JSON (docs/formats.md)"}},
      .run = runDetectors};
}

}  // namespace pm::cli
