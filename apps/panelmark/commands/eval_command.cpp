// panelmark eval: score a tracking result against the dataset's ground truth (DS/truth/).

#include <cstdio>
#include <iostream>

#include "apps/panelmark/commands/commands.h"
#include "apps/panelmark/json_output.h"
#include "engine/tracking/evaluation.h"

namespace pm::cli {
namespace {

template <int D>
nlohmann::json axis(const AxisErrors<D>& e) {
  nlohmann::json rmse = nlohmann::json::array(), mx = nlohmann::json::array();
  for (int k = 0; k < D; ++k) {
    rmse.push_back(e.rmse(k));
    mx.push_back(e.max_abs(k));
  }
  return {{"rmse", rmse}, {"max_abs", mx}, {"rmse_norm", e.rmse_norm}, {"max_norm", e.max_norm},
          {"count", e.count}};
}

nlohmann::json errors2d(const MfErrors2D& e) {
  return {{"visible", axis(e.visible)}, {"hidden", axis(e.hidden)}};
}

int runEval(const Args& a) {
  auto truth = openTruth(a.get("dataset"));
  if (!truth) return fail(truth.message());
  auto result = readTrackResult(a.get("result"));
  if (!result) return fail(result.message());
  auto rep = evaluateTrackResult(*result, *truth);
  if (!rep) return fail(rep.message());
  const EvaluationReport& r = *rep;
  nlohmann::json j = {
      {"dataset", a.get("dataset")},
      {"result", a.get("result")},
      {"supervision", result->supervision},
      {"detected_frame", r.detected_frame ? nlohmann::json(*r.detected_frame) : nlohmann::json(nullptr)},
      {"frames_scored", r.frames_scored},
      {"mf_count", r.mf_count},
      {"min_mf_count", r.min_mf_count},
      {"lost_mf_frames", r.lost_mf_frames},
      {"mf_2d_px", errors2d(r.both)},
      {"mf_2d_left_px", errors2d(r.left)},
      {"mf_2d_right_px", errors2d(r.right)},
      {"last_frame_visible_max_px", r.last_frame_visible_max_px},
      {"mf_2d_drift_px", axis(r.drift)},
      {"mf_3d_m", axis(r.mf_3d)},
      {"translation_m", axis(r.translation)},
      {"motion_T_m", axis(r.motion_T)},
      {"transfer_m", axis(r.transfer)},
      {"rotation_rmse_deg", r.rotation_rmse_deg},
      {"motions_scored", r.motions_scored}};
  std::printf("frames scored %d, detected at %s, MFs %d (min present %d, lost MF-frames %d)\n",
              r.frames_scored, r.detected_frame ? std::to_string(*r.detected_frame).c_str() : "none",
              r.mf_count, r.min_mf_count, r.lost_mf_frames);
  std::printf("MF 2D visible: RMSE %.3f px, max %.3f px (%ld); hidden: RMSE %.3f px, max %.3f px (%ld)\n",
              r.both.visible.rmse_norm, r.both.visible.max_norm, r.both.visible.count,
              r.both.hidden.rmse_norm, r.both.hidden.max_norm, r.both.hidden.count);
  std::printf("last frame visible max %.3f px; drift since re-init: RMSE %.3f px, max %.3f px\n",
              r.last_frame_visible_max_px, r.drift.rmse_norm, r.drift.max_norm);
  std::printf("MF 3D RMSE X %.2f Y %.2f Z %.2f mm, max |e| X %.2f Y %.2f Z %.2f mm\n",
              r.mf_3d.rmse.x() * 1e3, r.mf_3d.rmse.y() * 1e3, r.mf_3d.rmse.z() * 1e3,
              r.mf_3d.max_abs.x() * 1e3, r.mf_3d.max_abs.y() * 1e3, r.mf_3d.max_abs.z() * 1e3);
  std::printf("inter-frame translation RMSE %.2f mm (X %.2f Y %.2f Z %.2f), rotation RMSE %.3f deg, "
              "%d motions\n",
              r.translation.rmse_norm * 1e3, r.translation.rmse.x() * 1e3,
              r.translation.rmse.y() * 1e3, r.translation.rmse.z() * 1e3, r.rotation_rmse_deg,
              r.motions_scored);
  if (a.has("json"))
    if (auto s = writeJsonFile(j, a.get("json")); !s) return fail(s.message());
  return kExitOk;
}

}  // namespace

Command makeEvalCommand() {
  return Command{
      .name = "eval",
      .summary = "Score a tracking result against a simulated dataset's ground truth.",
      .options = {{"dataset", "DIR", "dataset folder with truth/", false, true},
                  {"result", "FILE", "tracking result (panelmark track --json)", false, true},
                  {"json", "FILE", "write the scores as JSON (docs/formats.md)"}},
      .details = "Errors: MF 2D per view (visible/hidden), MF 3D RMSE per axis, inter-frame\n"
                 "translation of the panel (at the true MF centroid), rotation, Table 5.1 transfer\n"
                 "errors. All max absolute error and RMSE per axis.",
      .run = runEval};
}

}  // namespace pm::cli
