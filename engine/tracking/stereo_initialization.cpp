#include "engine/tracking/stereo_initialization.h"

#include <algorithm>
#include <sstream>

#include "engine/geometry/epipolar.h"
#include "engine/geometry/triangulation.h"
#include "engine/tracking/coarse_gate.h"
#include "engine/tracking/lk_registration.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/stereo_gate_prediction.h"

namespace pm {

Expected<StereoCorrespondence> matchStereoMfs(const cv::Mat& left, const cv::Mat& right,
                                              const std::vector<Vec2>& mf_left, const LkOptions& lk,
                                              const CoarseGateOptions& gate,
                                              const MfRefinementOptions& refinement,
                                              std::vector<SupervisionEvent>* events,
                                              const StereoRig* rig, double restore_epipolar_px,
                                              const StereoGatePredictionOptions& prediction) {
  const LkMatches m = trackLk(left, right, mf_left, lk);
  for (size_t i = 0; i < mf_left.size(); ++i)
    if (!m.valid[i] && events) {
      std::ostringstream s;
      s << "LK residual " << m.residual[i] << " (gate " << lk.residual_max << ")";
      events->push_back({"lk_rejected", View::Right, static_cast<int>(i), s.str()});
    }
  // CamL's buffers are the reference topology; the flow is the disparity (5.4.3.1).
  GatePredictor predictor;
  if (rig && prediction.epipolar_plane)
    predictor = [&](const std::vector<int>& anchors, std::string* model) {
      // The gate passes the winning pair first, then the matches it accepted.
      const std::vector<int> winners(anchors.begin(), anchors.begin() + 2), accepted(anchors.begin() + 2, anchors.end());
      const StereoGatePrediction p = predictStereoFromAnchors(*rig, mf_left, m.points, winners, accepted, prediction);
      *model = describe(p);
      return p.ok ? p.right : std::vector<Vec2>{};
    };
  const GateResult g = coarseGate(mf_left, mf_left, m.points, m.valid, gate, View::Right, events, predictor);
  StereoCorrespondence out;
  out.lk_valid = m.valid;
  out.winner_found = g.winner_found;
  if (!g.winner_found) {
    std::ostringstream missing;
    for (size_t i = 0; i < mf_left.size(); ++i)
      if (!m.valid[i]) missing << (missing.tellp() > 0 ? ", " : "") << i;
    if (missing.tellp() > 0)
      return makeError("stereo initialization: no winning MF pair in CamR and no valid LK match "
                       "for MF(s) " + missing.str());
  }
  // Shi-Tomasi refinement in CamR, on the ROI of the gated matches (5.4.3.1).
  RefinedMfs r = refineMfs(right, g.points, refinement);
  out.predicted.assign(mf_left.size(), false);
  if (g.winner_found)
    for (size_t i = 0; i < mf_left.size(); ++i) out.predicted[i] = !g.accepted[i];
  out.matched = g.points;
  // A gate-moved MF with no corner at its predicted position: its own LK match is kept when that
  // refines to a corner on the CamL MF's epipolar line (SetupOptions::stereo_restore_epipolar_px).
  if (rig && restore_epipolar_px > 0) {
    const Mat3 F = rig->fundamental();
    for (size_t i = 0; i < mf_left.size(); ++i) {
      if (r.refined[i] || !m.valid[i] || (m.points[i] - g.points[i]).norm() < 1e-9) continue;
      const RefinedMfs lk = refineMfs(right, {m.points[i]}, refinement);
      if (!lk.refined[0]) continue;
      const auto d = epipolarDistances(F, rig->left.undistort(mf_left[i]), rig->right.undistort(lk.points[0]));
      if (d.right_px > restore_epipolar_px) continue;
      r.points[i] = lk.points[0];
      r.refined[i] = true;
      r.model_status[i] = lk.model_status[0];
      r.corner_points[i] = lk.corner_points[0];
      r.model_sigma_px[i] = lk.model_sigma_px[0];
      out.predicted[i] = false;
      out.matched[i] = m.points[i];
      if (events) {
        std::ostringstream s;
        s << "gate prediction had no corner; LK match kept (" << d.right_px << " px from the epipolar line)";
        events->push_back({"lk_restored", View::Right, static_cast<int>(i), s.str()});
      }
    }
  }
  out.right = r.points;
  out.refined = r.refined;
  out.model_status = r.model_status;
  out.corner_points = r.corner_points;
  out.model_sigma_px = r.model_sigma_px;
  if (events)
    for (size_t i = 0; i < r.refined.size(); ++i)
      if (!r.refined[i]) events->push_back({"not_refined", View::Right, static_cast<int>(i),
                                            "no Shi-Tomasi corner in the 9x9 window"});
  return out;
}

Expected<CorrectedStereoMfs> correctAndTriangulate(const StereoRig& rig, const std::vector<Vec2>& left,
                                                   const std::vector<Vec2>& right, int iterations) {
  const Mat3 F = rig.fundamental();
  const Mat3 KLi = rig.left.K.inverse(), KRi = rig.right.K.inverse();
  CorrectedStereoMfs out;
  out.xyz.resize(3, static_cast<Eigen::Index>(left.size()));
  for (size_t i = 0; i < left.size(); ++i) {
    Vec2 l = rig.left.undistort(left[i]), r = rig.right.undistort(right[i]);
    const auto before = epipolarDistances(F, l, r);
    out.max_epipolar_before_px = std::max({out.max_epipolar_before_px, before.left_px, before.right_px});
    sampsonCorrect(F, l, r, iterations);
    const auto after = epipolarDistances(F, l, r);
    out.max_epipolar_after_px = std::max({out.max_epipolar_after_px, after.left_px, after.right_px});
    auto X = triangulateLinear(rig, l, r);
    if (!X) return makeError("MF " + std::to_string(i) + ": " + X.message());
    out.xyz.col(static_cast<Eigen::Index>(i)) = *X;
    out.left.push_back(rig.left.project(KLi * l.homogeneous()));
    out.right.push_back(rig.right.project(KRi * r.homogeneous()));
  }
  return out;
}

}  // namespace pm
