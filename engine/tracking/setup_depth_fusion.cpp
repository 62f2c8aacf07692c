#include "engine/tracking/setup_depth_fusion.h"

#include <cmath>

#include <Eigen/Dense>

#include "engine/tracking/start_model_fusion.h"

namespace pm {

Mat3 stereoPointInformation(const StereoRig& rig, const Vec3& x, double sigma_px) {
  // Independent errors in the four coordinates: no common part, disparity sqrt(2) x the view's.
  return stereoPointInformation(rig, x, StereoPointNoise{sigma_px, std::sqrt(2.0) * sigma_px});
}

Vec3 fuseWithSetupPoint(const StereoRig& rig, const Vec3& measured, double measured_sigma_px, const Vec3& setup,
                        double setup_sigma_px, const RigidTransform& motion) {
  if (!measured.allFinite() || !setup.allFinite() || !(measured.z() > 0) || !(setup.z() > 0) ||
      !(measured_sigma_px > 0) || !(setup_sigma_px > 0))
    return measured;
  const Vec3 moved = motion.apply(setup);
  if (!(moved.z() > 0) || !(rig.right_to_left.apply(moved).z() > 0)) return measured;
  // The set-up point's information in the set-up frame, rotated into the current frame.
  const Mat3 is = motion.R * stereoPointInformation(rig, setup, setup_sigma_px) * motion.R.transpose();
  const Mat3 im = stereoPointInformation(rig, measured, measured_sigma_px);
  const Mat3 sum = is + im;
  const Vec3 fused = sum.ldlt().solve(is * moved + im * measured);
  return fused.allFinite() ? fused : measured;
}

}  // namespace pm
