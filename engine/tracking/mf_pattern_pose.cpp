#include "engine/tracking/mf_pattern_pose.h"

#include <cmath>

#include <Eigen/Dense>

namespace pm {
namespace {

Mat3 rotationFromVector(const Vec3& w) {
  const double a = w.norm();
  if (a < 1e-12) return Mat3::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// Predicted offsets of every MF under the motion p = (rotation vector, translation).
std::vector<Vec2> predict(const PatternView& v, const Eigen::Matrix<double, 6, 1>& p) {
  const Mat3 R = rotationFromVector(p.head<3>());
  std::vector<Vec2> out(v.points.size());
  for (size_t i = 0; i < v.points.size(); ++i)
    out[i] = v.camera.project(R * (v.points[i] - v.centroid) + v.centroid + p.tail<3>()) - v.init_px[i];
  return out;
}

}  // namespace

PatternView makePatternView(const PinholeCamera& camera, const std::vector<Vec3>& points) {
  PatternView v;
  v.camera = camera;
  v.points = points;
  for (const Vec3& x : points) {
    v.init_px.push_back(camera.project(x));
    v.centroid += x;
  }
  if (!points.empty()) v.centroid /= double(points.size());
  return v;
}

double PatternPose::rotationDeg() const { return rotation.norm() * 180.0 / M_PI; }

PatternPose fitPatternPose(const PatternView& v, const std::vector<Vec2>& offsets, const std::vector<char>& use,
                           const Vec2& start_offset, const PatternPose* start, int iterations) {
  PatternPose out;
  std::vector<size_t> idx;
  for (size_t i = 0; i < v.points.size() && i < offsets.size() && i < use.size(); ++i)
    if (use[i]) idx.push_back(i);
  if (idx.size() < 4 || !(v.centroid.z() > 0.0)) return out;
  // Start: the rotation and depth shift of `start`, the centroid's ideal projection moved by the
  // image offset.
  Eigen::Matrix<double, 6, 1> p = Eigen::Matrix<double, 6, 1>::Zero();
  const Vec3& c = v.centroid;
  if (start && start->ok) p.head<3>() = start->rotation, p(5) = start->translation.z();
  const double z = c.z() + p(5);
  if (!(z > 0.0)) return out;
  p(3) = (start_offset.x() / v.camera.K(0, 0) + c.x() / c.z()) * z - c.x();
  p(4) = (start_offset.y() / v.camera.K(1, 1) + c.y() / c.z()) * z - c.y();
  const int m = int(2 * idx.size());
  auto residual = [&](const Eigen::Matrix<double, 6, 1>& q) {
    const std::vector<Vec2> pr = predict(v, q);
    Eigen::VectorXd r(m);
    for (size_t k = 0; k < idx.size(); ++k) r.segment<2>(2 * long(k)) = pr[idx[k]] - offsets[idx[k]];
    return r;
  };
  // Analytic Jacobian of the ideal pinhole projection (the rig's mild distortion left out) and,
  // for the rotation, of a small rotation applied after the current one: the exact residual with
  // an approximate Jacobian converges to the same minimum, at a fifth of the cost of differences
  // (detection <= 1 ms per frame pair).
  auto jacobian = [&](const Eigen::Matrix<double, 6, 1>& q) {
    const Mat3 R = rotationFromVector(q.head<3>());
    Eigen::MatrixXd J(m, 6);
    for (size_t k = 0; k < idx.size(); ++k) {
      const Vec3 a = R * (v.points[idx[k]] - v.centroid);
      const Vec3 x = a + v.centroid + q.tail<3>();
      Eigen::Matrix<double, 2, 3> P;
      P << v.camera.K(0, 0) / x.z(), 0.0, -v.camera.K(0, 0) * x.x() / (x.z() * x.z()),
          0.0, v.camera.K(1, 1) / x.z(), -v.camera.K(1, 1) * x.y() / (x.z() * x.z());
      Mat3 skew;
      skew << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
      J.block<2, 3>(2 * long(k), 0) = -P * skew;
      J.block<2, 3>(2 * long(k), 3) = P;
    }
    return J;
  };
  Eigen::VectorXd r = residual(p);
  double cost = r.squaredNorm(), lambda = 1e-3;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::MatrixXd J = jacobian(p);
    const Eigen::Matrix<double, 6, 6> N = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Eigen::Matrix<double, 6, 6> A = N;
      A.diagonal() *= 1.0 + lambda;
      const Eigen::Matrix<double, 6, 1> dp = -A.ldlt().solve(g);
      if (!dp.allFinite()) break;
      // The rotation step is applied after the current rotation (the Jacobian's), the
      // translation added.
      Eigen::Matrix<double, 6, 1> q = p;
      const Eigen::AngleAxisd turned(rotationFromVector(dp.head<3>()) * rotationFromVector(p.head<3>()));
      q.head<3>() = turned.angle() * turned.axis();
      q.tail<3>() += dp.tail<3>();
      const Eigen::VectorXd rq = residual(q);
      if (rq.allFinite() && rq.squaredNorm() < cost) {
        const double gain = cost - rq.squaredNorm();
        p = q, r = rq, cost = rq.squaredNorm(), lambda = std::max(1e-7, lambda * 0.1), improved = true;
        if (gain < 1e-8 * (1.0 + cost)) it = iterations;  // converged
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  out.rotation = p.head<3>();
  out.translation = p.tail<3>();
  out.offsets = predict(v, p);
  out.ok = true;
  for (const Vec2& o : out.offsets) out.ok = out.ok && o.allFinite();
  return out;
}

}  // namespace pm
