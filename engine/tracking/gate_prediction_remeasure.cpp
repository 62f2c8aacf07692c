#include "engine/tracking/gate_prediction_remeasure.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/geometry/epipolar.h"
#include "engine/tracking/mf_refinement.h"

namespace pm {

std::vector<bool> remeasureGatePredictions(const cv::Mat& left, const cv::Mat& right, const StereoRig& rig,
                                           std::vector<Vec2>& pl, std::vector<Vec2>& pr,
                                           const std::vector<bool>& predicted, const StereoCornerResult& first,
                                           const LeftCornerModels& lm, const SetupOptions& o,
                                           std::vector<SupervisionEvent>* events) {
  const size_t n = std::min({pl.size(), pr.size(), predicted.size(), first.applied.size(),
                             first.registered_right.size(), first.disagreement_px.size()});
  std::vector<bool> out(pl.size(), false);
  const GatePredictionRemeasureOptions& g = o.gate_prediction_remeasure;
  if (!g.enabled || !o.stereo_corner.enabled) return out;
  const Mat3 F = rig.fundamental();
  for (size_t i = 0; i < n; ++i) {
    const double gap = first.disagreement_px[i];
    if (!predicted[i] || first.applied[i] || !std::isfinite(gap) || gap <= g.min_disagreement_px) continue;
    const Vec2 reg = first.registered_right[i];
    std::ostringstream s;
    s.precision(3);
    s << "CamR corner refined around the gate's prediction is " << gap
      << " px from where the stereo registration finds CamL's MF";
    auto kept = [&](const std::string& why) {
      if (events) events->push_back({"gate_prediction_kept", View::Right, static_cast<int>(i), s.str() + "; " + why});
    };
    if (!rig.right.contains(reg)) {
      kept("the registration left the image: kept");
      continue;
    }
    // 4.2.1's refinement at the registration, with the corner model paired with CamL's as at set-up.
    RefinedMfs c = refineMfs(right, {reg}, o.refinement);
    if (!c.refined[0]) {
      kept("no Shi-Tomasi corner there: kept");
      continue;
    }
    std::vector<Vec2> ql = {pl[i]}, qr = {c.points[0]};
    if (i < lm.status.size() && i < lm.corner_points.size()) {
      std::vector<CornerModelStatus> ls = {lm.status[i]};
      keepCornerModelInBothViews(ql, ls, {lm.corner_points[i]}, {true}, qr, c.model_status, c.corner_points,
                                 c.refined, o.refinement.corner_model.unpaired_max_shift_px);
    }
    const double epi = epipolarDistances(F, rig.left.undistort(ql[0]), rig.right.undistort(qr[0])).right_px;
    if (!(epi <= o.stereo_restore_epipolar_px)) {
      std::ostringstream w;
      w << "its corner there is " << epi << " px from the epipolar line (limit " << o.stereo_restore_epipolar_px
        << "): kept";
      kept(w.str());
      continue;
    }
    // The stereo corner step on the re-measured pair. A registration from it that lands within
    // the window again confirms the corner (CamL's MF is there); its own 1 px test then decides,
    // as for any measured pair, between the stereo corners and the per-view corners.
    const Vec2 measured = qr[0];
    const StereoCornerResult again = refineStereoCorners(left, right, ql, qr, {true}, o.stereo_corner);
    const double gap2 = again.disagreement_px[0];
    if (!(gap2 <= g.min_disagreement_px)) {
      std::ostringstream w;
      if (std::isfinite(gap2))
        w << "the registration from its corner there lands " << gap2 << " px from it (limit "
          << g.min_disagreement_px << "): kept";
      else
        w << "the registration from its corner there failed: kept";
      kept(w.str());
      continue;
    }
    s << ": re-measured there (corner " << (measured - pr[i]).norm() << " px from the predicted one, "
      << epi << " px from the epipolar line, registration from it " << gap2 << " px), "
      << (again.applied[0] ? "stereo corners applied" : "per-view corners (registration beyond max_disagreement_px)");
    if (events) events->push_back({"gate_prediction_remeasured", View::Right, static_cast<int>(i), s.str()});
    pl[i] = ql[0];
    pr[i] = qr[0];
    out[i] = true;
  }
  return out;
}

}  // namespace pm
