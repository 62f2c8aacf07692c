#include "engine/geometry/pose_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace pm {
namespace {

// The pose after a small update: rotation vector w (left-multiplied), translation dt.
RigidTransform updated(const RigidTransform& p, const Eigen::Matrix<double, 6, 1>& d) {
  const Vec3 w = d.head<3>();
  const double a = w.norm();
  const Mat3 dR = a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Mat3::Identity();
  return {dR * p.R, dR * p.t + d.tail<3>()};
}

// Where pose p puts reference point X in view v (0 = CamL, 1 = CamR).
Vec2 projectInView(const StereoRig& rig, int v, const RigidTransform& p, const Vec3& X) {
  const Vec3 Y = p.apply(X);
  return v == 0 ? rig.left.project(rig.right_to_left.apply(Y)) : rig.right.project(Y);
}

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

struct Observation {
  int mf, view;
};

}  // namespace

Matrix6 anchorJacobian(const RigidTransform& pose, const Vec3& anchor) {
  Matrix6 B = Matrix6::Identity();
  B.block<3, 3>(3, 0) = -skew(pose.apply(anchor));  // w x Y = -[Y]x w
  return B;
}

Eigen::Matrix<double, 6, 1> priorError(const RigidTransform& pose, const PosePrior& prior) {
  const Eigen::AngleAxisd aa(Mat3(pose.R * prior.predicted.R.transpose()));
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = aa.angle() * aa.axis();
  e.tail<3>() = pose.apply(prior.anchor) - prior.predicted.apply(prior.anchor);
  return e;
}

PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const PoseObservations& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& o, const PosePrior* prior) {
  const std::vector<Vec2>* mf[2] = {&mf_left, &mf_right};
  std::vector<Observation> obs;
  std::vector<int> distinct;
  for (int v = 0; v < 2; ++v)
    for (int k : v == 0 ? used.left : used.right)
      if (finite((*mf[v])[size_t(k)])) {
        obs.push_back({k, v});
        distinct.push_back(k);
      }
  // MF by MF, CamL before CamR (the summation order of the both-view fit).
  std::stable_sort(obs.begin(), obs.end(), [](const Observation& a, const Observation& b) { return a.mf < b.mf; });
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());

  RigidTransform pose = initial;
  Matrix6 information = Matrix6::Zero();
  if (distinct.size() >= 3) {
    for (int it = 0; it < o.max_iterations; ++it) {
      Matrix6 H = Matrix6::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      // Numeric Jacobian (the projections include the lens distortion): the pose perturbed by h
      // along each parameter, the same for every observation.
      double h[6];
      RigidTransform perturbed[6];
      for (int j = 0; j < 6; ++j) {
        Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
        h[j] = j < 3 ? 1e-6 : 1e-6 * 3.0;  // radians / metres at ~3 m
        d[j] = h[j];
        perturbed[j] = updated(pose, d);
      }
      for (const Observation& ob : obs) {
        const Vec3 X = reference.col(ob.mf);
        const Vec2& m = (*mf[ob.view])[size_t(ob.mf)];
        const Vec2 e = projectInView(rig, ob.view, pose, X) - m;
        Eigen::Matrix<double, 2, 6> J;
        for (int j = 0; j < 6; ++j) J.col(j) = (projectInView(rig, ob.view, perturbed[j], X) - m - e) / h[j];
        const double n = e.norm();  // Huber weight per view's 2D residual
        const double w = n <= o.huber_px ? 1.0 : o.huber_px / n;
        H += w * J.transpose() * J;
        g += w * J.transpose() * e;
      }
      information = H;
      if (prior) {  // the prior's residual e(pose) + B d, weighted by its information
        const Matrix6 B = anchorJacobian(pose, prior->anchor);
        H += B.transpose() * prior->information * B;
        g += B.transpose() * prior->information * priorError(pose, *prior);
      }
      const Eigen::Matrix<double, 6, 1> step = H.ldlt().solve(-g);
      if (!step.allFinite()) break;
      pose = updated(pose, step);
      if (step.norm() < o.step_epsilon) break;
    }
  }
  const size_t n = size_t(reference.cols());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  PoseRefinement out{pose, information, std::vector<double>(n, kInf), std::vector<double>(n, kInf),
                     std::vector<double>(n, kInf), 0.0};
  std::vector<double>* res[2] = {&out.residual_left_px, &out.residual_right_px};
  for (size_t k = 0; k < n; ++k) {
    for (int v = 0; v < 2; ++v)
      if (finite((*mf[v])[k]))
        (*res[v])[k] = (projectInView(rig, v, pose, reference.col(long(k))) - (*mf[v])[k]).norm();
    out.residual_px[k] = std::max(out.residual_left_px[k], out.residual_right_px[k]);
  }
  double s = 0.0;
  for (const Observation& ob : obs) s += std::pow((*res[ob.view])[size_t(ob.mf)], 2);
  out.rms_px = obs.empty() ? 0.0 : std::sqrt(s / double(obs.size()));
  return out;
}

PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const std::vector<int>& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& options) {
  // As before the per-view observations: an MF is used only where both its positions are finite.
  PoseObservations both;
  for (int k : used)
    if (finite(mf_left[size_t(k)]) && finite(mf_right[size_t(k)])) {
      both.left.push_back(k);
      both.right.push_back(k);
    }
  return refinePoseByReprojection(rig, reference, mf_left, mf_right, both, initial, options);
}

}  // namespace pm
