#include "engine/tracking/start_model_fusion.h"

#include <cmath>
#include <limits>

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

Mat3 stereoPointInformation(const StereoRig& rig, const Vec3& x, const StereoPointNoise& noise) {
  Eigen::Matrix<double, 4, 3> J;
  J.topRows<2>() = pinholeJacobian(rig.left.K, rig.right_to_left.apply(x)) * rig.right_to_left.R;
  J.bottomRows<2>() = pinholeJacobian(rig.right.K, x);
  // e_L = c + u_L, e_R = c + u_R: var(c) + var(u) = view^2, 2 var(u) = disparity^2.
  const double v = noise.view_sigma_px * noise.view_sigma_px;
  const double u = 0.5 * noise.disparity_sigma_px * noise.disparity_sigma_px;
  const double c = std::max(v - u, 0.0);
  Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
  S.diagonal().setConstant(c + u);
  S(0, 2) = S(2, 0) = S(1, 3) = S(3, 1) = c;
  return J.transpose() * S.ldlt().solve(J);
}

int StartModelFusion::fusedCount() const {
  int k = 0;
  for (bool f : fused) k += f ? 1 : 0;
  return k;
}

StartModelFusion fuseStartIntoModel(const StereoRig& rig, const Points3& setup_cloud, const Points3& start_cloud,
                                    const std::vector<bool>& measured, const RigidTransform& setup_to_start,
                                    const StereoPointNoise& setup_noise, const StereoPointNoise& start_noise,
                                    double max_chi2) {
  const long n = setup_cloud.cols();
  StartModelFusion out;
  out.model = setup_cloud;
  out.fused.assign(size_t(n), false);
  out.chi2.assign(size_t(n), std::numeric_limits<double>::quiet_NaN());
  out.setup_image_sigma_px.assign(size_t(n), std::numeric_limits<double>::quiet_NaN());
  if (start_cloud.cols() != n) return out;
  const RigidTransform start_to_setup = setup_to_start.inverse();
  const Mat3& R = setup_to_start.R;
  for (long i = 0; i < n; ++i) {
    if (!measured.empty() && (size_t(i) >= measured.size() || !measured[size_t(i)])) continue;
    const Vec3 xs = setup_cloud.col(i), xm = start_cloud.col(i);
    if (!xs.allFinite() || !xm.allFinite() || !(xs.z() > 0) || !(xm.z() > 0)) continue;
    const Vec3 moved = setup_to_start.apply(xs);
    if (!(moved.z() > 0) || !(rig.right_to_left.apply(moved).z() > 0)) continue;
    // Both estimates in the start frame: the set-up point's information rotated by the pose.
    const Mat3 is = R * stereoPointInformation(rig, xs, setup_noise) * R.transpose();
    const Mat3 im = stereoPointInformation(rig, xm, start_noise);
    const Mat3 cov_s = is.inverse();
    const Eigen::Matrix<double, 2, 3> jl =
        pinholeJacobian(rig.left.K, rig.right_to_left.apply(moved)) * rig.right_to_left.R;
    const Eigen::Matrix<double, 2, 3> jr = pinholeJacobian(rig.right.K, moved);
    const double image_var = ((jl * cov_s * jl.transpose()).trace() + (jr * cov_s * jr.transpose()).trace()) / 4.0;
    out.setup_image_sigma_px[size_t(i)] = std::sqrt(image_var);
    const Vec3 d = xm - moved;
    const double chi2 = d.dot((cov_s + im.inverse()).ldlt().solve(d));  // covariance of the difference
    out.chi2[size_t(i)] = chi2;
    if (!(std::sqrt(image_var) > start_noise.view_sigma_px) || !(chi2 <= max_chi2)) continue;
    const Vec3 fused = (is + im).ldlt().solve(is * moved + im * xm);
    if (!fused.allFinite()) continue;
    out.model.col(i) = start_to_setup.apply(fused);
    out.fused[size_t(i)] = true;
  }
  return out;
}

}  // namespace pm
