#include "engine/tracking/setup_controller.h"

#include <sstream>

#include <opencv2/imgproc.hpp>

#include "engine/geometry/epipolar.h"
#include "engine/tracking/gate_prediction_remeasure.h"
#include "engine/tracking/lk_registration.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/signature_patch.h"
#include "engine/tracking/silhouette_edge_run.h"
#include "engine/tracking/silhouette_rematch.h"
#include "engine/tracking/stereo_corner_noise.h"
#include "engine/tracking/stereo_corner_refinement.h"
#include "engine/tracking/stereo_initialization.h"
#include "engine/tracking/optics_blur.h"
#include "engine/tracking/stereo_corner_model_pairing.h"
#include "engine/tracking/topology_buffers.h"

namespace pm {
namespace {

Expected<cv::Mat> greyFrame(const cv::Mat& m, const char* name, const PinholeCamera& cam) {
  if (m.empty()) return makeError(std::string("set-up: the ") + name + " frame is empty");
  if (m.cols != cam.width || m.rows != cam.height) {
    std::ostringstream s;
    s << "set-up: the " << name << " frame is " << m.cols << "x" << m.rows
      << " but the calibration expects " << cam.width << "x" << cam.height;
    return makeError(s.str());
  }
  if (m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3))
    return makeError(std::string("set-up: the ") + name + " frame is not 8-bit grey or BGR");
  cv::Mat g;
  if (m.channels() == 3) cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  else g = m;
  return g;
}

// Hole and silhouette refinements (our additions; hole_centre_refinement.h,
// silhouette_corner_refinement.h) as events, and the silhouette fit of every MF that is not a hole.
// With `guide` (the other view's fits), an MF whose own fit fails is fitted again with the other
// view's edge directions; with `guided_only`, only that second fit runs, for MFs not yet Refined in
// `results` (CamL, once CamR's fits are known).
void refineSilhouettes(const cv::Mat& grey, const cv::Mat& background, std::vector<Vec2>& points,
                       std::vector<bool>& refined, const std::vector<HoleCentreResult>& holes,
                       const SetupOptions& o, View view, std::vector<SupervisionEvent>& events,
                       std::vector<SilhouetteCornerResult>& results,
                       const std::vector<SilhouetteCornerResult>* guide, bool guided_only) {
  const double half = o.refinement.window_px / 2.0;
  const double noise = estimateNoiseSigma(grey(mfRoi(points, o.refinement.roi_reserve_px, grey.size())));
  results.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    std::ostringstream s;
    if (i < holes.size() && holes[i].status == HoleCentreStatus::Refined) {
      if (view == View::Left && !guided_only) {
        s << "round hole: radius " << holes[i].radius_px << " px, contrast " << holes[i].contrast_grey
          << " grey, residual " << holes[i].residual_sigma << " sigma_n, centre std " << holes[i].centre_std_px << " px";
        events.push_back({"hole_centre", view, static_cast<int>(i), s.str()});
      }
      continue;
    }
    const bool corner = i < refined.size() && refined[i];
    const SilhouetteCornerResult* g =
        guide && i < guide->size() && (*guide)[i].status == SilhouetteCornerStatus::Refined ? &(*guide)[i] : nullptr;
    SilhouetteCornerResult r = results[i];
    if (guided_only) {
      if (r.status == SilhouetteCornerStatus::Refined || !g) continue;
      r = refineSilhouetteCorner(grey, background, points[i], half, noise, o.silhouette, corner, g);
    } else {
      r = refineSilhouetteCorner(grey, background, points[i], half, noise, o.silhouette, corner);
      if (r.status != SilhouetteCornerStatus::Refined && g)
        r = refineSilhouetteCorner(grey, background, points[i], half, noise, o.silhouette, corner, g);
    }
    results[i] = r;
    if (r.status != SilhouetteCornerStatus::Refined) continue;
    s << "silhouette vertex moved " << (r.vertex - points[i]).norm() << " px" << (g && guided_only ? " (edge directions of the other view)" : "")
      << ": angle " << r.angle_deg << " deg, contrast " << r.contrast_sigma << " sigma_n, residual "
      << r.residual_sigma << " sigma_n, std " << r.vertex_std_px << " px";
    events.push_back({"silhouette_corner", view, static_cast<int>(i), s.str()});
    points[i] = r.vertex;
    if (i < refined.size()) refined[i] = true;
  }
}

// The edge-run fit (silhouette_edge_run.h) of every MF that is not a hole and that the disk fits
// left unrefined, or refined only to a click's precision, in this view; seeded by the edge
// directions of this view's and the other view's disk fit (whichever ran); the more precise
// accepted vertex wins.
void refineSilhouetteRuns(const cv::Mat& grey, const cv::Mat& background, std::vector<Vec2>& points,
                          std::vector<bool>& refined, const std::vector<HoleCentreResult>& holes,
                          const SetupOptions& o, View view, std::vector<SupervisionEvent>& events,
                          std::vector<SilhouetteCornerResult>& results,
                          const std::vector<SilhouetteCornerResult>& other) {
  if (!o.silhouette_run.enabled || !o.silhouette.enabled) return;
  const double half = o.refinement.window_px / 2.0;
  const double noise = estimateNoiseSigma(grey(mfRoi(points, o.refinement.roi_reserve_px, grey.size())));
  auto ran = [](const SilhouetteCornerResult& r) {
    return r.status != SilhouetteCornerStatus::Disabled && r.status != SilhouetteCornerStatus::OutsideImage &&
           (r.normal_rad[0] != 0.0 || r.normal_rad[1] != 0.0);
  };
  for (size_t i = 0; i < points.size() && i < results.size(); ++i) {
    if (i < holes.size() && holes[i].status == HoleCentreStatus::Refined) continue;
    // A disk fit accepted as precise as a corner must be (max_vertex_std_px) stays; one accepted
    // only under the click bar (max_vertex_std_click_px) is replaced by a more precise run.
    const bool disk = results[i].status == SilhouetteCornerStatus::Refined;
    if (disk && results[i].vertex_std_px <= o.silhouette.max_vertex_std_px) continue;
    const bool corner = i < refined.size() && refined[i] && !disk;
    SilhouetteCornerResult best{points[i]};
    const SilhouetteCornerResult* seeds[2] = {&results[i], i < other.size() ? &other[i] : nullptr};
    for (const SilhouetteCornerResult* seed : seeds) {
      if (!seed || !ran(*seed)) continue;
      const SilhouetteCornerResult r = refineSilhouetteEdgeRun(grey, background, points[i], half, noise, o.silhouette,
                                                               o.silhouette_run, corner, seed->normal_rad, seed->blur_px);
      if (r.status == SilhouetteCornerStatus::Refined &&
          (best.status != SilhouetteCornerStatus::Refined || r.vertex_std_px < best.vertex_std_px))
        best = r;
    }
    if (best.status != SilhouetteCornerStatus::Refined) continue;
    if (disk && best.vertex_std_px >= results[i].vertex_std_px) continue;
    std::ostringstream s;
    s << "silhouette vertex moved " << (best.vertex - points[i]).norm() << " px from edge runs of "
      << best.run_px[0] << " and " << best.run_px[1] << " px: angle " << best.angle_deg << " deg, contrast "
      << best.contrast_sigma << " sigma_n, residual " << best.residual_sigma << " sigma_n, std "
      << best.vertex_std_px << " px";
    events.push_back({"silhouette_edge_run", view, static_cast<int>(i), s.str()});
    results[i] = best;
    points[i] = best.vertex;
    if (i < refined.size()) refined[i] = true;
  }
}

}  // namespace

Expected<SetupReport> runSetup(const SetupInput& in, const StereoRig& rig, const SetupOptions& o) {
  if (in.clicks.size() < 3)
    return makeError("set-up: " + std::to_string(in.clicks.size()) +
                     " MF clicks given; at least 3 are needed (the thesis uses 6-12)");
  auto il = greyFrame(in.init_left, "initialization left", rig.left);
  if (!il) return il.error();
  auto ir = greyFrame(in.init_right, "initialization right", rig.right);
  if (!ir) return ir.error();
  auto bl = greyFrame(in.background_left, "background left", rig.left);
  if (!bl) return bl.error();
  auto br = greyFrame(in.background_right, "background right", rig.right);
  if (!br) return br.error();
  for (size_t i = 0; i < in.clicks.size(); ++i)
    if (!rig.left.contains(in.clicks[i])) {
      std::ostringstream s;
      s << "set-up: click " << i << " (" << in.clicks[i].x() << ", " << in.clicks[i].y()
        << ") is outside the " << rig.left.width << "x" << rig.left.height << " left image";
      return makeError(s.str());
    }

  SetupReport rep;
  // 4.2.1: refine the clicks in CamL.
  RefinedMfs left = refineMfs(*il, in.clicks, o.refinement);
  rep.refined_left = left.refined;
  for (size_t i = 0; i < left.refined.size(); ++i)
    if (!left.refined[i])
      rep.events.push_back({"not_refined", View::Left, static_cast<int>(i),
                            "no Shi-Tomasi corner in the 9x9 window; the click is kept"});
  std::vector<SilhouetteCornerResult> sil_left, sil_right;
  refineSilhouettes(*il, *bl, left.points, rep.refined_left, left.hole, o, View::Left, rep.events, sil_left,
                    nullptr, false);
  // 4.2.1 / 5.4.3.1: CamR correspondences.
  const std::vector<Vec2> matched_from = left.points;
  auto stereo = matchStereoMfs(*il, *ir, left.points, o.stereo_lk, o.gate, o.refinement, &rep.events,
                               &rig, o.stereo_restore_epipolar_px, o.stereo_gate_prediction);
  if (!stereo) return makeError("set-up: " + stereo.message());
  rep.refined_right = stereo->refined;
  // The optics' blur, from the corner model's fits before any pairing moved a point (optics_blur.h).
  rep.data.setup_blur_sigma_px = medianFittedBlur(left.model_sigma_px, stereo->model_sigma_px);
  // The model's corners paired like with like (stereo_corner_model_pairing.h): a registered
  // disparity where both views accepted the model, the accepted view's corner registered into the
  // other where only one did. A hole centre is its disk fit's point, whatever the corner model said.
  {
    std::vector<CornerModelStatus> ls = left.model_status, rs = stereo->model_status;
    for (size_t i = 0; i < ls.size() && i < rs.size(); ++i)
      if (i < left.hole.size() && left.hole[i].status == HoleCentreStatus::Refined)
        ls[i] = rs[i] = CornerModelStatus::Disabled;
    const std::vector<Vec2> before_left = left.points, before_right = stereo->right;
    const std::vector<CornerModelStatus> ls_before = ls, rs_before = rs;
    const CornerModelPairing pairing =
        pairCornerModels(*il, left.points, ls, matched_from, *ir, stereo->right, rs, stereo->matched,
                         o.refinement.corner_model, o.stereo_corner.lk_window_px);
    for (size_t i = 0; i < pairing.transferred.size(); ++i) {
      if (!pairing.transferred[i] && !pairing.registered[i]) continue;
      std::ostringstream s;
      const double ml = (left.points[i] - before_left[i]).norm(), mr = (stereo->right[i] - before_right[i]).norm();
      if (pairing.registered[i]) {
        s << "model corners in both views: registered disparity (CamL moved " << ml << " px, CamR " << mr << " px)";
        rep.events.push_back({"corner_model_registered", View::Right, static_cast<int>(i), s.str()});
        continue;
      }
      const bool l = ls_before[i] == CornerModelStatus::Refined;
      (l ? stereo->model_status : left.model_status)[i] = CornerModelStatus::Transferred;
      (l ? stereo->refined : left.refined)[i] = true;
      (l ? rep.refined_right : rep.refined_left)[i] = true;
      s << (l ? "CamL" : "CamR") << "'s model corner registered into " << (l ? "CamR" : "CamL") << " ("
        << cornerModelStatusName(l ? rs_before[i] : ls_before[i]) << " there): moved " << (l ? mr : ml) << " px";
      rep.events.push_back({"corner_model_transferred", l ? View::Right : View::Left, static_cast<int>(i), s.str()});
    }
  }
  // The blur model's corner only where both views accepted it (keepCornerModelInBothViews).
  keepCornerModelInBothViews(left.points, left.model_status, left.corner_points, left.refined, stereo->right,
                             stereo->model_status, stereo->corner_points, stereo->refined,
                             o.refinement.corner_model.unpaired_max_shift_px);
  refineSilhouettes(*ir, *br, stereo->right, rep.refined_right, left.hole, o, View::Right, rep.events, sil_right,
                    &sil_left, false);
  refineSilhouettes(*il, *bl, left.points, rep.refined_left, left.hole, o, View::Left, rep.events, sil_left,
                    &sil_right, true);
  // Both views' disk fits are known: the edge runs of what they left unrefined (the results are
  // copied: each view's seeds are the other's disk fits, not its edge-run results).
  const std::vector<SilhouetteCornerResult> disk_left = sil_left, disk_right = sil_right;
  refineSilhouetteRuns(*il, *bl, left.points, rep.refined_left, left.hole, o, View::Left, rep.events, sil_left,
                       disk_right);
  refineSilhouetteRuns(*ir, *br, stereo->right, rep.refined_right, left.hole, o, View::Right, rep.events, sil_right,
                       disk_left);
  rematchSilhouettesInRight(rig, *il, *ir, *br, left.points, stereo->right, stereo->lk_valid, rep.refined_right,
                            left.hole, sil_left, sil_right, o, rep.events, &matched_from);
  std::vector<Vec2> mfl = left.points, mfr = stereo->right;
  std::vector<bool> both(mfl.size());
  // Corner MFs only: a hole centre or a silhouette vertex is already a fitted model's point.
  for (size_t i = 0; i < both.size(); ++i) {
    const bool hole = i < left.hole.size() && left.hole[i].status == HoleCentreStatus::Refined;
    const bool silhouette = (i < sil_left.size() && sil_left[i].status == SilhouetteCornerStatus::Refined) ||
                            (i < sil_right.size() && sil_right[i].status == SilhouetteCornerStatus::Refined);
    both[i] = left.refined[i] && stereo->refined[i] && !hole && !silhouette;
    rep.data.mf_kind.push_back(hole ? MfKind::Hole : silhouette ? MfKind::Silhouette : MfKind::Corner);
    for (int v = 0; v < 2; ++v) {
      const std::vector<SilhouetteCornerResult>& sil = v == 0 ? sil_left : sil_right;
      SilhouetteEdges e;
      if (!hole && i < sil.size() && sil[i].status == SilhouetteCornerStatus::Refined)
        e = {{sil[i].normal_rad[0], sil[i].normal_rad[1]}, sil[i].blur_px};
      (v == 0 ? rep.data.silhouette_edges_left : rep.data.silhouette_edges_right).push_back(e);
    }
  }
  // StereoCornerOptions::noise_reference_sigma_grey: the disparity estimates weighted for the
  // init frames' noise (the same options for the gate predictions' re-measurement).
  // (The options come back unchanged, bit for bit, below the reference noise.)
  const StereoCornerNoise corner_noise = stereoCornerOptionsAtNoise(o.stereo_corner, *il, *ir, mfl, mfr);
  if (corner_noise.ratio > 1.0) rep.events.push_back({"stereo_corner_noise", View::Right, -1, corner_noise.describe()});
  SetupOptions so = o;
  so.stereo_corner = corner_noise.options;
  const StereoCornerResult stereo_corners = refineStereoCorners(*il, *ir, mfl, mfr, both, so.stereo_corner, &rep.events);
  remeasureGatePredictions(*il, *ir, rig, mfl, mfr, stereo->predicted, stereo_corners,
                           {left.model_status, left.corner_points}, so, &rep.events);
  // 5.4.3.1: Sampson, twice; triangulation.
  auto corrected = correctAndTriangulate(rig, mfl, mfr, o.sampson_iterations);
  if (!corrected) return makeError("set-up: " + corrected.message());
  rep.max_epipolar_before_px = corrected->max_epipolar_before_px;

  InitializationData& d = rep.data;
  d.panel_type = in.panel_type;
  d.init_left = il->clone();
  d.init_right = ir->clone();
  d.background_left = bl->clone();
  d.background_right = br->clone();
  d.mf_left = corrected->left;
  d.mf_right = corrected->right;
  d.mf_3d = corrected->xyz;
  // 4.2.4: signatures; 4.2.3: buffers.
  auto pl = makeSignaturePatches(d.init_left, d.background_left, d.mf_left, o.patch);
  auto pr = makeSignaturePatches(d.init_right, d.background_right, d.mf_right, o.patch);
  for (size_t i = 0; i < d.mf_right.size(); ++i)
    if (pr.rects[i].area() == 0)
      return makeError("set-up: MF " + std::to_string(i) + " falls outside the right image");
  d.patches_left = std::move(pl.patches);
  d.patch_rects_left = std::move(pl.rects);
  d.patches_right = std::move(pr.patches);
  d.patch_rects_right = std::move(pr.rects);
  d.topology_left = makeTopologyBuffers(d.mf_left);
  d.topology_right = makeTopologyBuffers(d.mf_right);
  rep.quality = assessSetupQuality(d, rig, o.quality, rep.events);
  return rep;
}

}  // namespace pm
