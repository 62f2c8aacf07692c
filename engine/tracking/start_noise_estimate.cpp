#include "engine/tracking/start_noise_estimate.h"

#include <cmath>
#include <sstream>

#include "engine/tracking/reinitialization_controller.h"

namespace pm {

SetupReinitOffset measureSetupReinitOffset(const InitializationData& init, const StereoRig& rig,
                                           const ReinitializationOptions& reinit) {
  SetupReinitOffset out;
  auto re = reinitialize(init, rig, init.init_left, init.init_right, reinit);
  if (!re) {
    out.failure = "start noise at the set-up pose: " + re.message();
    return out;
  }
  double view2 = 0.0, disp2 = 0.0;
  for (int i = 0; i < init.mfCount(); ++i) {
    const size_t k = size_t(i);
    if ((k < re->predicted_left.size() && re->predicted_left[k]) ||
        (k < re->predicted_right.size() && re->predicted_right[k]))
      continue;
    const Vec2 dl = re->mf_left[k] - init.mf_left[k], dr = re->mf_right[k] - init.mf_right[k];
    if (!dl.allFinite() || !dr.allFinite()) continue;
    view2 += dl.squaredNorm() + dr.squaredNorm();  // 4 axis terms
    disp2 += (dl - dr).squaredNorm();              // 2 axis terms
    ++out.mfs;
  }
  if (out.mfs > 0) {
    out.view_px = std::sqrt(view2 / (4.0 * out.mfs));
    out.disparity_px = std::sqrt(disp2 / (2.0 * out.mfs));
  }
  return out;
}

Expected<StartNoiseEstimate> startNoiseFromOffset(const SetupReinitOffset& offset, const StereoPointNoise& floor) {
  if (!offset.failure.empty()) return makeError(offset.failure);
  StartNoiseEstimate out;
  out.offset_view_px = offset.view_px;
  out.offset_disparity_px = offset.disparity_px;
  out.mfs = offset.mfs;
  out.noise.view_sigma_px = std::hypot(floor.view_sigma_px, offset.view_px);
  out.noise.disparity_sigma_px = std::hypot(floor.disparity_sigma_px, offset.disparity_px);
  return out;
}

Expected<StartNoiseEstimate> estimateStartNoiseAtSetupPose(const InitializationData& init, const StereoRig& rig,
                                                           const ReinitializationOptions& reinit,
                                                           const StereoPointNoise& floor) {
  return startNoiseFromOffset(measureSetupReinitOffset(init, rig, reinit), floor);
}

SupervisionEvent applyStartNoiseFromSetup(const InitializationData& init, const StereoRig& rig,
                                          const ReinitializationOptions& reinit, FineSupervisionOptions& fine) {
  const StereoPointNoise floor{fine.start_fusion_start_view_sigma_px, fine.start_fusion_start_disparity_sigma_px};
  const bool stored = init.setup_reinit_offset.has_value();
  auto est = startNoiseFromOffset(stored ? *init.setup_reinit_offset : measureSetupReinitOffset(init, rig, reinit),
                                  floor);
  std::ostringstream s;
  if (est) {
    fine.start_fusion_start_view_sigma_px = est->noise.view_sigma_px;
    fine.start_fusion_start_disparity_sigma_px = est->noise.disparity_sigma_px;
    s << "re-initialized at the set-up pose, " << est->mfs << " MFs " << est->offset_view_px
      << " px RMS per view (disparity " << est->offset_disparity_px << ") from the set-up's: start noise "
      << est->noise.view_sigma_px << " px per view, disparity " << est->noise.disparity_sigma_px;
  } else {
    s << est.message() << "; start noise kept at " << floor.view_sigma_px << " / " << floor.disparity_sigma_px;
  }
  s << (stored ? " (measured at set-up)"
               : " (measured now: the initialization folder was written before the set-up stored it)");
  return {"start_noise", View::Left, -1, s.str()};
}

}  // namespace pm
