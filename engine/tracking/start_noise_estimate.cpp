#include "engine/tracking/start_noise_estimate.h"

#include <cmath>

#include "engine/tracking/reinitialization_controller.h"

namespace pm {

Expected<StartNoiseEstimate> estimateStartNoiseAtSetupPose(const InitializationData& init, const StereoRig& rig,
                                                           const ReinitializationOptions& reinit,
                                                           const StereoPointNoise& floor) {
  auto re = reinitialize(init, rig, init.init_left, init.init_right, reinit);
  if (!re) return makeError("start noise at the set-up pose: " + re.message());
  StartNoiseEstimate out;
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
    out.offset_view_px = std::sqrt(view2 / (4.0 * out.mfs));
    out.offset_disparity_px = std::sqrt(disp2 / (2.0 * out.mfs));
  }
  out.noise.view_sigma_px = std::hypot(floor.view_sigma_px, out.offset_view_px);
  out.noise.disparity_sigma_px = std::hypot(floor.disparity_sigma_px, out.offset_disparity_px);
  return out;
}

}  // namespace pm
