#include "engine/tracking/silhouette_rematch.h"

#include <sstream>

#include "engine/geometry/epipolar.h"
#include "engine/tracking/lk_registration.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/noise_estimate.h"
#include "engine/tracking/silhouette_edge_run.h"

namespace pm {

void rematchSilhouettesInRight(const StereoRig& rig, const cv::Mat& il, const cv::Mat& ir, const cv::Mat& br,
                               const std::vector<Vec2>& left, std::vector<Vec2>& right,
                               const std::vector<bool>& lk_valid, std::vector<bool>& refined_right,
                               const std::vector<HoleCentreResult>& holes,
                               const std::vector<SilhouetteCornerResult>& sil_left,
                               std::vector<SilhouetteCornerResult>& sil_right, const SetupOptions& o,
                               std::vector<SupervisionEvent>& events, const std::vector<Vec2>* matched_from) {
  if (o.stereo_restore_epipolar_px <= 0 || !o.silhouette.enabled) return;
  const double half = o.refinement.window_px / 2.0;
  const double noise = estimateNoiseSigma(ir(mfRoi(right, o.refinement.roi_reserve_px, ir.size())));
  const Mat3 F = rig.fundamental();
  for (size_t i = 0; i < left.size() && i < right.size(); ++i) {
    if (refined_right[i]) continue;
    // LK's precision (~0.1 px): a CamL point moved less than that is the point CamR was matched from.
    constexpr double kSameCamLPointPx = 0.1;
    const bool moved =
        matched_from && i < matched_from->size() && (left[i] - (*matched_from)[i]).norm() > kSameCamLPointPx;
    if (lk_valid[i] && !moved) continue;
    if (i < holes.size() && holes[i].status == HoleCentreStatus::Refined) continue;
    if (i >= sil_left.size() || sil_left[i].status != SilhouetteCornerStatus::Refined) continue;
    const LkMatches m = trackLk(il, ir, {left[i]}, o.stereo_lk);
    if (!m.points[0].allFinite() || !rig.right.contains(m.points[0])) continue;
    SilhouetteCornerResult r =
        refineSilhouetteCorner(ir, br, m.points[0], half, noise, o.silhouette, false, &sil_left[i]);
    if (r.status != SilhouetteCornerStatus::Refined && o.silhouette_run.enabled)
      r = refineSilhouetteEdgeRun(ir, br, m.points[0], half, noise, o.silhouette, o.silhouette_run, false,
                                  sil_left[i].normal_rad, sil_left[i].blur_px);
    if (r.status != SilhouetteCornerStatus::Refined) continue;
    const auto d = epipolarDistances(F, rig.left.undistort(left[i]), rig.right.undistort(r.vertex));
    if (d.right_px > o.stereo_restore_epipolar_px) continue;
    std::ostringstream s;
    s << "silhouette MF matched again from CamL's vertex: moved " << (r.vertex - right[i]).norm()
      << " px from its previous CamR position, " << d.right_px << " px from the epipolar line";
    events.push_back({"silhouette_rematched", View::Right, static_cast<int>(i), s.str()});
    right[i] = r.vertex;
    sil_right[i] = r;
    refined_right[i] = true;
  }
}

}  // namespace pm
