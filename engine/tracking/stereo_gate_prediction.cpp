#include "engine/tracking/stereo_gate_prediction.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "engine/geometry/epipolar.h"
#include "engine/geometry/triangulation.h"

namespace pm {
namespace {

// Smallest / largest principal standard deviation of a set of 2D points (0 when degenerate).
Eigen::Vector2d principalStd(const std::vector<Vec2>& p) {
  if (p.size() < 2) return Eigen::Vector2d::Zero();
  Vec2 mean = Vec2::Zero();
  for (const auto& x : p) mean += x;
  mean /= static_cast<double>(p.size());
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (const auto& x : p) c += (x - mean) * (x - mean).transpose();
  c /= static_cast<double>(p.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c);
  return es.eigenvalues().cwiseMax(0.0).cwiseSqrt();  // ascending
}

}  // namespace

StereoGatePrediction predictStereoFromAnchors(const StereoRig& rig, const std::vector<Vec2>& mf_left,
                                              const std::vector<Vec2>& matched_right,
                                              const std::vector<int>& winners,
                                              const std::vector<int>& accepted,
                                              const StereoGatePredictionOptions& o) {
  StereoGatePrediction out;
  // An accepted match anchors the plane only on CamL's epipolar line: the acceptance box lets a
  // match lie 3.5 px off it, and one such anchor tilts the plane by pixels at the pattern's far side.
  std::vector<int> anchors = winners;
  const Mat3 F = rig.fundamental();
  for (int a : accepted) {
    const auto d = epipolarDistances(F, rig.left.undistort(mf_left[a]), rig.right.undistort(matched_right[a]));
    if (d.right_px <= o.anchor_epipolar_px)
      anchors.push_back(a);
    else
      ++out.anchors_off_epipolar;
  }
  // Each anchor: triangulated in CamR (the rig's frame, whose axis points at the fixation),
  // its CamR normalized coordinates (u, v) and inverse depth 1/Z.
  std::vector<Vec2> uv, px;
  std::vector<double> w;
  for (int a : anchors) {
    auto X = triangulateLinear(rig, rig.left.undistort(mf_left[a]), rig.right.undistort(matched_right[a]));
    if (!X || X->z() <= 0 || rig.right_to_left.apply(*X).z() <= 0) continue;
    uv.push_back(X->head<2>() / X->z());
    px.push_back(mf_left[a]);
    w.push_back(1.0 / X->z());
  }
  out.anchors_used = static_cast<int>(w.size());
  if (w.empty()) return out;
  // The plane n.X = 1 (CamR), i.e. 1/Z = n.(u, v, 1); without a fit, 1/Z = the anchors' mean.
  Vec3 n(0, 0, 0);
  for (double x : w) n.z() += x / static_cast<double>(w.size());
  if (w.size() >= 3) {
    const double spread = principalStd(px).x(), extent = principalStd(mf_left).y();
    if (extent > 0 && spread >= o.min_plane_spread_ratio * extent) {
      Eigen::MatrixXd A(static_cast<Eigen::Index>(w.size()), 3);
      Eigen::VectorXd b(static_cast<Eigen::Index>(w.size()));
      for (size_t i = 0; i < w.size(); ++i) {
        A.row(static_cast<Eigen::Index>(i)) << uv[i].x(), uv[i].y(), 1.0;
        b(static_cast<Eigen::Index>(i)) = w[i];
      }
      n = A.colPivHouseholderQr().solve(b);
      out.plane = true;
    }
  }
  const double w_min = *std::min_element(w.begin(), w.end()), w_max = *std::max_element(w.begin(), w.end());
  const Vec3 c = rig.leftCentre();
  // CamL's ray C + s d meets the plane n.X = 1 at s = (1 - n.C) / (n.d).
  auto meet = [&](const Vec3& plane, const Vec3& d) { return c + (1.0 - plane.dot(c)) / plane.dot(d) * d; };
  out.right.resize(mf_left.size());
  for (size_t k = 0; k < mf_left.size(); ++k) {
    const Vec3 d = rig.right_to_left.R.transpose() * rig.left.ray(mf_left[k]);
    Vec3 X = meet(n, d);
    // Within the anchors' depth range: a curved panel (the fender) departs from any plane most at
    // the pattern's corners, where the plane is extrapolated (and a plane can miss the ray).
    const double wk = X.z() > 0 ? 1.0 / X.z() : w_max;
    if (!(wk >= w_min && wk <= w_max && rig.right_to_left.apply(X).z() > 0))
      X = meet(Vec3(0, 0, std::clamp(wk, w_min, w_max)), d);
    out.right[k] = rig.right.project(X);
  }
  out.ok = true;
  return out;
}

std::string describe(const StereoGatePrediction& p) {
  std::ostringstream s;
  if (!p.ok) return "epipolar prediction failed; translation kept";
  s << "on the epipolar line at " << (p.plane ? "the plane of " : "the mean depth of ") << p.anchors_used
    << " anchors";
  if (p.anchors_off_epipolar > 0) s << " (" << p.anchors_off_epipolar << " accepted matches off the epipolar line left out)";
  return s.str();
}

}  // namespace pm
