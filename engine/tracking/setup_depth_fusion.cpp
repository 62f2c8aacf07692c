#include "engine/tracking/setup_depth_fusion.h"

#include <Eigen/Dense>

namespace pm {
namespace {

// d(projectIdeal(x)) / dx for a pinhole camera with matrix K, point x in its frame.
Eigen::Matrix<double, 2, 3> pinholeJacobian(const Mat3& K, const Vec3& x) {
  const double iz = 1.0 / x.z();
  Eigen::Matrix<double, 2, 3> dn;  // normalized coordinates
  dn << iz, 0.0, -x.x() * iz * iz, 0.0, iz, -x.y() * iz * iz;
  return K.topLeftCorner<2, 2>() * dn;
}

}  // namespace

Mat3 stereoPointInformation(const StereoRig& rig, const Vec3& x, double sigma_px) {
  const Vec3 xl = rig.right_to_left.apply(x);
  const Eigen::Matrix<double, 2, 3> jr = pinholeJacobian(rig.right.K, x);
  const Eigen::Matrix<double, 2, 3> jl = pinholeJacobian(rig.left.K, xl) * rig.right_to_left.R;
  return (jr.transpose() * jr + jl.transpose() * jl) / (sigma_px * sigma_px);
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
