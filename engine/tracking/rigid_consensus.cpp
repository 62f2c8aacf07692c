#include "engine/tracking/rigid_consensus.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/geometry/rigid_motion.h"
#include "engine/geometry/triangulation.h"

namespace pm {
namespace {

Vec2 projectLeft(const StereoRig& rig, const Vec3& x) { return rig.left.project(rig.right_to_left.apply(x)); }

struct Score {
  int inliers = 0;
  double cost = std::numeric_limits<double>::max();  // sum of squared residuals, truncated
};

Score score(const StereoRig& rig, const Points3& X, const StereoMfMatches& m, const RigidTransform& M,
            double tol, std::vector<bool>* in_l = nullptr, std::vector<bool>* in_r = nullptr) {
  Score s{0, 0.0};
  const double t2 = tol * tol;
  for (int i = 0; i < X.cols(); ++i) {
    const Vec3 x = M.apply(X.col(i));
    for (int v = 0; v < 2; ++v) {
      const bool valid = v == 0 ? m.valid_left[i] : m.valid_right[i];
      bool in = false;
      if (valid) {
        const Vec2 p = v == 0 ? projectLeft(rig, x) : rig.right.project(x);
        const double e2 = (p - (v == 0 ? m.left[i] : m.right[i])).squaredNorm();
        in = std::isfinite(e2) && e2 <= t2;
        s.cost += in ? e2 : t2;
        s.inliers += in;
      } else {
        s.cost += t2;
      }
      if (v == 0 && in_l) (*in_l)[i] = in;
      if (v == 1 && in_r) (*in_r)[i] = in;
    }
  }
  return s;
}

// The update d = (rotation vector, translation) applied about `centre` (the moved cloud's
// centroid): rotating about the CamR origin, 3 m away, would couple every rotation with a
// large translation and leave the normal equations badly conditioned.
RigidTransform compose(const RigidTransform& M, const Eigen::Matrix<double, 6, 1>& d, const Vec3& centre) {
  const Vec3 w = d.head<3>();
  const double a = w.norm();
  const Mat3 dR = a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Mat3::Identity();
  return {dR * M.R, dR * (M.t - centre) + centre + d.tail<3>()};
}

// Levenberg-Marquardt on the reprojection error of the used matches (numeric Jacobian, 6 DoF);
// with robust_px > 0 each (MF, view) residual is weighted by Cauchy's 1 / (1 + (e / robust_px)^2),
// recomputed every step (iteratively re-weighted least squares). The damping lets a start
// several degrees off (a hypothesis from three clustered MFs) reach the minimum, where plain
// Gauss-Newton's first step can overshoot and stop.
RigidTransform refine(const StereoRig& rig, const Points3& X, const StereoMfMatches& m,
                      const std::vector<bool>& in_l, const std::vector<bool>& in_r, RigidTransform M,
                      int iterations, double robust_px = 0.0) {
  const int n = static_cast<int>(X.cols());
  std::vector<double> w(2 * n, 1.0);
  auto residuals = [&](const RigidTransform& T, bool reweight) {
    std::vector<double> r;
    for (int i = 0; i < n; ++i) {
      const Vec3 x = T.apply(X.col(i));
      for (int v = 0; v < 2; ++v) {
        if (!(v == 0 ? in_l[i] : in_r[i])) continue;
        const Vec2 e = (v == 0 ? projectLeft(rig, x) : rig.right.project(x)) - (v == 0 ? m.left[i] : m.right[i]);
        if (reweight && robust_px > 0) w[2 * i + v] = 1.0 / (1.0 + e.squaredNorm() / (robust_px * robust_px));
        const double sw = std::sqrt(w[2 * i + v]);
        r.push_back(sw * e.x());
        r.push_back(sw * e.y());
      }
    }
    return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size())).eval();
  };
  double lambda = 1e-3;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::VectorXd r0 = residuals(M, true);
    if (r0.size() < 6 || !r0.allFinite()) break;
    Vec3 centre = Vec3::Zero();
    int used = 0;
    for (int i = 0; i < n; ++i)
      if (in_l[i] || in_r[i]) { centre += M.apply(X.col(i)); ++used; }
    centre /= std::max(1, used);
    Eigen::MatrixXd J(r0.size(), 6);
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d(k) = 1e-6;  // rad or m: both far below the motion's scale
      J.col(k) = (residuals(compose(M, d, centre), false) - r0) / 1e-6;
    }
    const Eigen::Matrix<double, 6, 6> H = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = -J.transpose() * r0;
    bool improved = false;
    Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Eigen::Matrix<double, 6, 6> A = H;
      A.diagonal() += lambda * H.diagonal();
      step = A.ldlt().solve(g);
      if (!step.allFinite()) break;
      const RigidTransform next = compose(M, step, centre);
      if (residuals(next, false).squaredNorm() <= r0.squaredNorm()) {
        M = next;
        improved = true;
        lambda = std::max(1e-9, lambda * 0.1);
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved || step.norm() < 1e-9) break;
  }
  return M;
}

}  // namespace

RigidConsensus fitRigidConsensus(const StereoRig& rig, const Points3& X, const StereoMfMatches& m,
                                 const RigidConsensusParams& p, const std::vector<RigidTransform>& prior) {
  const int n = static_cast<int>(X.cols());
  RigidConsensus out;
  out.inlier_left.assign(n, false);
  out.inlier_right.assign(n, false);
  std::vector<int> stereo;
  std::vector<Vec3> current(n, Vec3::Zero());
  for (int i = 0; i < n; ++i) {
    if (!m.valid_left[i] || !m.valid_right[i]) continue;
    auto x = triangulateLinear(rig, rig.left.undistort(m.left[i]), rig.right.undistort(m.right[i]));
    if (!x || !x->allFinite()) continue;
    current[i] = *x;
    stereo.push_back(i);
  }
  const int k = static_cast<int>(stereo.size());
  Score best;
  best.inliers = -1;
  RigidTransform best_m;
  // A hypothesis that every valid match supports cannot be beaten on inliers; the Gauss-Newton
  // refinement below then fits all of them whichever such hypothesis started it, so the search
  // stops there (p.stop_when_all_agree).
  int valid = 0;
  for (int i = 0; i < n; ++i) valid += (m.valid_left[i] ? 1 : 0) + (m.valid_right[i] ? 1 : 0);
  const auto done = [&] { return p.stop_when_all_agree && best.inliers >= valid; };
  for (const RigidTransform& M : prior) {
    const Score s = score(rig, X, m, M, p.inlier_px);
    if (s.inliers > best.inliers || (s.inliers == best.inliers && s.cost < best.cost)) {
      best = s;
      best_m = M;
    }
  }
  // Every triple of stereo-matched MFs (10 MFs: 120 triples; 40 MFs: 9880, still < 1 ms each).
  for (int a = 0; a < k && !done(); ++a)
    for (int b = a + 1; b < k && !done(); ++b)
      for (int c = b + 1; c < k && !done(); ++c) {
        Points3 from(3, 3), to(3, 3);
        const int idx[3] = {stereo[a], stereo[b], stereo[c]};
        for (int j = 0; j < 3; ++j) { from.col(j) = X.col(idx[j]); to.col(j) = current[idx[j]]; }
        // The triple's own shape must match the init's (rigid: pairwise distances kept);
        // triangulated depth is noisy, so this only removes gross mismatches.
        auto M = estimateRigidArun(from, to);
        if (!M) continue;
        const Score s = score(rig, X, m, *M, p.inlier_px);
        if (s.inliers > best.inliers || (s.inliers == best.inliers && s.cost < best.cost)) {
          best = s;
          best_m = *M;
        }
      }
  // One view's matches alone (the other view occluded or mismatched): RANSAC PnP of the init
  // MFs in that view (ideal pixels), scored like the triples on both views.
  for (int v = 0; v < 2 && !done(); ++v) {
    const bool lv = v == 0;
    const PinholeCamera& cam = lv ? rig.left : rig.right;
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (int i = 0; i < n; ++i) {
      if (!(lv ? m.valid_left[i] : m.valid_right[i])) continue;
      const Vec3 x = X.col(i);
      const Vec2 u = cam.undistort(lv ? m.left[i] : m.right[i]);
      obj.emplace_back(x.x(), x.y(), x.z());
      img.emplace_back(u.x(), u.y());
    }
    if (static_cast<int>(obj.size()) < std::max(4, p.min_inliers / 2)) continue;
    cv::Mat K(3, 3, CV_64F), rvec, tvec;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K.at<double>(r, c) = cam.K(r, c);
    bool ok = false;
    try {
      ok = cv::solvePnPRansac(obj, img, K, cv::noArray(), rvec, tvec, false, p.pnp_iterations,
                              static_cast<float>(p.inlier_px), 0.999, cv::noArray(), cv::SOLVEPNP_EPNP);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) continue;
    cv::Mat Rcv;
    cv::Rodrigues(rvec, Rcv);
    RigidTransform P;  // init (CamR frame) -> current, in this view's frame
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) P.R(r, c) = Rcv.at<double>(r, c);
      P.t(r) = tvec.at<double>(r);
    }
    const RigidTransform M = lv ? rig.right_to_left.inverse() * P : P;
    const Score s = score(rig, X, m, M, p.inlier_px);
    if (s.inliers > best.inliers || (s.inliers == best.inliers && s.cost < best.cost)) {
      best = s;
      best_m = M;
    }
  }
  if (best.inliers < p.min_inliers) return out;
  RigidTransform M = best_m;
  for (int r = 0; r < std::max(1, p.rounds); ++r) {
    score(rig, X, m, M, p.inlier_px, &out.inlier_left, &out.inlier_right);
    M = refine(rig, X, m, out.inlier_left, out.inlier_right, M, p.refine_iterations);
  }
  const Score s = score(rig, X, m, M, p.inlier_px, &out.inlier_left, &out.inlier_right);
  if (s.inliers < p.min_inliers) return out;
  out.found = true;
  out.motion = M;
  out.inliers = s.inliers;
  double ss = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x = M.apply(X.col(i));
    out.predicted_left.push_back(projectLeft(rig, x));
    out.predicted_right.push_back(rig.right.project(x));
    if (out.inlier_left[i]) ss += (out.predicted_left[i] - m.left[i]).squaredNorm();
    if (out.inlier_right[i]) ss += (out.predicted_right[i] - m.right[i]).squaredNorm();
  }
  out.rms_px = std::sqrt(ss / std::max(1, s.inliers));
  return out;
}

RigidTransform refineRigidMotion(const StereoRig& rig, const Points3& X, const StereoMfMatches& m,
                                 const RigidTransform& motion, int iterations, double robust_px) {
  return refine(rig, X, m, m.valid_left, m.valid_right, motion, iterations, robust_px);
}

double maxProjectionSigma(const StereoRig& rig, const Points3& X, const StereoMfMatches& m,
                          const RigidTransform& motion, double sigma_px) {
  const int n = static_cast<int>(X.cols());
  Vec3 centre = Vec3::Zero();
  for (int i = 0; i < n; ++i) centre += motion.apply(X.col(i));
  centre /= std::max(1, n);
  const auto project = [&](const RigidTransform& T, int i, int v) {
    const Vec3 x = T.apply(X.col(i));
    return v == 0 ? projectLeft(rig, x) : rig.right.project(x);
  };
  // d projection(MF i, view v) / d (rotation about the centre, translation), numeric.
  const auto jacobian = [&](int i, int v) {
    Eigen::Matrix<double, 2, 6> J;
    const Vec2 p0 = project(motion, i, v);
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d(k) = 1e-6;
      J.col(k) = (project(compose(motion, d, centre), i, v) - p0) / 1e-6;
    }
    return J;
  };
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < n; ++i)
    for (int v = 0; v < 2; ++v)
      if (v == 0 ? m.valid_left[i] : m.valid_right[i]) {
        const Eigen::Matrix<double, 2, 6> J = jacobian(i, v);
        H += J.transpose() * J;
      }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(H);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(0) > 1e-12 * std::max(1.0, eig.eigenvalues()(5))))
    return std::numeric_limits<double>::infinity();
  const Eigen::Matrix<double, 6, 6> C = sigma_px * sigma_px * H.inverse();
  double worst = 0.0;
  for (int i = 0; i < n; ++i)
    for (int v = 0; v < 2; ++v) {
      const Eigen::Matrix<double, 2, 6> J = jacobian(i, v);
      const Eigen::Matrix2d P = J * C * J.transpose();
      worst = std::max(worst, std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(P).eigenvalues()(1))));
    }
  return worst;
}

void projectMotion(const StereoRig& rig, const Points3& X, const RigidTransform& motion,
                   std::vector<Vec2>& left, std::vector<Vec2>& right) {
  left.clear();
  right.clear();
  for (int i = 0; i < X.cols(); ++i) {
    const Vec3 x = motion.apply(X.col(i));
    left.push_back(projectLeft(rig, x));
    right.push_back(rig.right.project(x));
  }
}

Mat3 localMotionHomography(const StereoRig& rig, bool left_view, const Points3& X,
                           const RigidTransform& motion, int i, const Vec2& init_px) {
  const PinholeCamera& cam = left_view ? rig.left : rig.right;
  const RigidTransform E = left_view ? rig.right_to_left : RigidTransform{};
  // The motion in the view's frame and the init MFs' plane there (n^T X = d).
  const RigidTransform Mv = E * motion * E.inverse();
  const Points3 Xv = E.applyAll(X);
  const Vec3 c = Xv.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd((Xv.colwise() - c).transpose(), Eigen::ComputeThinV);
  Vec3 nrm = svd.matrixV().col(2);
  const double d = nrm.dot(c);
  const Mat3 Hn = Mv.R + Mv.t * nrm.transpose() / d;  // normalized camera coordinates
  // Exact image-pixel map near the MF (undistort, plane homography, distort), sampled at 4
  // points 10 px around it and turned into one homography.
  auto map = [&](const Vec2& px) {
    const Vec3 ray = cam.ray(px);
    return cam.project(Hn * ray);
  };
  std::vector<cv::Point2f> a, b;
  for (const Vec2& o : {Vec2(-10, -10), Vec2(10, -10), Vec2(10, 10), Vec2(-10, 10)}) {
    const Vec2 q = init_px + o, r = map(q);
    a.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
    b.emplace_back(static_cast<float>(r.x()), static_cast<float>(r.y()));
  }
  const cv::Mat h = cv::getPerspectiveTransform(a, b);
  Mat3 H;
  for (int r = 0; r < 3; ++r)
    for (int cc = 0; cc < 3; ++cc) H(r, cc) = h.at<double>(r, cc);
  // Through the MF's own projection (the MF need not lie on the fitted plane).
  const Vec3 xi = motion.apply(X.col(i));
  const Vec2 target = left_view ? rig.left.project(rig.right_to_left.apply(xi)) : rig.right.project(xi);
  const Vec2 now = (H * init_px.homogeneous()).hnormalized();
  Mat3 T = Mat3::Identity();
  T(0, 2) = target.x() - now.x();
  T(1, 2) = target.y() - now.y();
  return T * H;
}

}  // namespace pm
