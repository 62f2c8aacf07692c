#include "engine/calib/wand_calibration.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/calib/opencv_conversions.h"
#include "engine/geometry/triangulation.h"

namespace pm::calib {
namespace {

using Vec8 = Eigen::Matrix<double, 8, 1>;

// One wand position: centre + unit direction; the LEDs sit at centre +- (L/2) * direction.
struct Wand {
  Vec3 centre;
  Vec3 dir;
};

Vec8 wandResidual(const StereoRig& rig, const Wand& w, double L, const WandFrame& f) {
  const Vec3 A = w.centre + 0.5 * L * w.dir;  // large LED
  const Vec3 B = w.centre - 0.5 * L * w.dir;
  Vec8 r;
  r.segment<2>(0) = rig.right.project(A) - f.right.large;
  r.segment<2>(2) = rig.right.project(B) - f.right.small;
  r.segment<2>(4) = rig.left.project(rig.right_to_left.apply(A)) - f.left.large;
  r.segment<2>(6) = rig.left.project(rig.right_to_left.apply(B)) - f.left.small;
  return r;
}

// Two unit vectors orthogonal to d.
void tangentBasis(const Vec3& d, Vec3& e1, Vec3& e2) {
  e1 = (std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(d).normalized();
  e2 = d.cross(e1);
}

Wand applyLocal(const Wand& w, const Eigen::Matrix<double, 5, 1>& u) {
  Vec3 e1, e2;
  tangentBasis(w.dir, e1, e2);
  return {w.centre + u.head<3>(), (w.dir + u(3) * e1 + u(4) * e2).normalized()};
}

RigidTransform applyGlobal(const RigidTransform& T, const Eigen::Matrix<double, 6, 1>& g) {
  const double a = g.head<3>().norm();
  const Mat3 dR = a > 0 ? Eigen::AngleAxisd(a, g.head<3>() / a).toRotationMatrix() : Mat3::Identity();
  return {dR * T.R, T.t + g.tail<3>()};
}

double totalCost(const StereoRig& rig, const std::vector<Wand>& w, double L,
                 const std::vector<const WandFrame*>& f) {
  double c = 0;
  for (size_t i = 0; i < f.size(); ++i) c += wandResidual(rig, w[i], L, *f[i]).squaredNorm();
  return c;
}

// Levenberg-Marquardt on [6 pose | 5 per wand], numeric Jacobian per block (each wand only
// touches its own 8 residuals, so the Jacobian is cheap; the normal matrix is dense but small).
void bundleAdjust(StereoRig& rig, std::vector<Wand>& wands, double L,
                  const std::vector<const WandFrame*>& f, int max_iterations) {
  const int n = int(f.size());
  const int P = 6 + 5 * n;
  double lambda = 1e-3;
  double cost = totalCost(rig, wands, L, f);
  const double h = 1e-7;
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::MatrixXd JtJ = Eigen::MatrixXd::Zero(P, P);
    Eigen::VectorXd Jtr = Eigen::VectorXd::Zero(P);
    for (int i = 0; i < n; ++i) {
      const Vec8 r0 = wandResidual(rig, wands[size_t(i)], L, *f[size_t(i)]);
      Eigen::Matrix<double, 8, 11> J;
      for (int k = 0; k < 6; ++k) {
        Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
        g(k) = h;
        StereoRig moved = rig;
        moved.right_to_left = applyGlobal(rig.right_to_left, g);
        J.col(k) = (wandResidual(moved, wands[size_t(i)], L, *f[size_t(i)]) - r0) / h;
      }
      for (int k = 0; k < 5; ++k) {
        Eigen::Matrix<double, 5, 1> u = Eigen::Matrix<double, 5, 1>::Zero();
        u(k) = h;
        J.col(6 + k) = (wandResidual(rig, applyLocal(wands[size_t(i)], u), L, *f[size_t(i)]) - r0) / h;
      }
      const auto Jg = J.leftCols<6>();
      const auto Jl = J.rightCols<5>();
      const int o = 6 + 5 * i;
      JtJ.topLeftCorner<6, 6>() += Jg.transpose() * Jg;
      JtJ.block<6, 5>(0, o) += Jg.transpose() * Jl;
      JtJ.block<5, 6>(o, 0) += Jl.transpose() * Jg;
      JtJ.block<5, 5>(o, o) += Jl.transpose() * Jl;
      Jtr.head<6>() += Jg.transpose() * r0;
      Jtr.segment<5>(o) += Jl.transpose() * r0;
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = -A.ldlt().solve(Jtr);
      StereoRig trial = rig;
      trial.right_to_left = applyGlobal(rig.right_to_left, step.head<6>());
      std::vector<Wand> tw(wands.size());
      for (int i = 0; i < n; ++i)
        tw[size_t(i)] = applyLocal(wands[size_t(i)], step.segment<5>(6 + 5 * i));
      const double c = totalCost(trial, tw, L, f);
      if (c < cost) {
        const double gain = (cost - c) / std::max(cost, 1e-300);
        rig = trial;
        wands = tw;
        cost = c;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain < 1e-12) return;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) return;
  }
}

}  // namespace

Expected<WandCalibrationResult> calibrateWand(const std::vector<WandFrame>& frames,
                                              const PinholeCamera& left, const PinholeCamera& right,
                                              const WandCalibrationOptions& o) {
  if (!(o.led_distance_m > 0)) return makeError("wand: the LED distance must be positive");
  WandCalibrationResult res;
  res.frames_given = int(frames.size());
  if (int(frames.size()) < o.min_frames)
    return makeError("too few wand frames with both LEDs in both images: " +
                     std::to_string(frames.size()) + ", at least " + std::to_string(o.min_frames) +
                     " needed");
  // Normalized (undistorted, K removed) coordinates for the essential matrix.
  std::vector<cv::Point2d> nr, nl;
  for (const auto& f : frames) {
    for (const Vec2* p : {&f.right.large, &f.right.small}) {
      const Vec3 r = right.ray(*p);
      nr.emplace_back(r.x(), r.y());
    }
    for (const Vec2* p : {&f.left.large, &f.left.small}) {
      const Vec3 r = left.ray(*p);
      nl.emplace_back(r.x(), r.y());
    }
  }
  const double fmean = 0.25 * (left.K(0, 0) + left.K(1, 1) + right.K(0, 0) + right.K(1, 1));
  cv::Mat mask;
  // Points 1 = CamR, points 2 = CamL: recoverPose's (R, t) maps CamR into CamL.
  const cv::Mat E = cv::findEssentialMat(nr, nl, 1.0, cv::Point2d(0, 0), cv::RANSAC,
                                         o.ransac_confidence, o.ransac_threshold_px / fmean, mask);
  if (E.empty() || E.rows != 3)
    return makeError("wand: no essential matrix found (are the LEDs labelled consistently?)");
  cv::Mat Rcv, tcv;
  cv::recoverPose(E, nr, nl, Rcv, tcv, 1.0, cv::Point2d(0, 0), mask);
  StereoRig rig;
  rig.name = "sspme";
  rig.left = left;
  rig.right = right;
  rig.right_to_left = {toMat3(Rcv), toVec3(tcv).normalized()};

  std::vector<const WandFrame*> used;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (mask.at<uchar>(int(2 * i)) && mask.at<uchar>(int(2 * i + 1))) used.push_back(&frames[i]);
    else res.skipped.push_back({frames[i].left_source + " + " + frames[i].right_source,
                                "epipolar outlier in the essential-matrix RANSAC"});
  }
  if (int(used.size()) < o.min_frames)
    return makeError("too few consistent wand frames: " + std::to_string(used.size()) +
                     " after RANSAC, at least " + std::to_string(o.min_frames) + " needed");

  // Scale: the median triangulated LED distance of the unit-baseline rig must equal L.
  auto triangulatePair = [&](const StereoRig& r, const WandFrame& f, Vec3& A, Vec3& B) {
    auto a = triangulateLinear(r, r.left.undistort(f.left.large), r.right.undistort(f.right.large));
    auto b = triangulateLinear(r, r.left.undistort(f.left.small), r.right.undistort(f.right.small));
    if (!a || !b) return false;
    A = *a;
    B = *b;
    return true;
  };
  std::vector<double> d;
  for (const auto* f : used) {
    Vec3 A, B;
    if (triangulatePair(rig, *f, A, B)) d.push_back((A - B).norm());
  }
  if (d.empty()) return makeError("wand: no LED pair could be triangulated");
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  const double scale = o.led_distance_m / d[d.size() / 2];
  rig.right_to_left.t *= scale;
  res.initial_baseline_m = rig.baseline();

  std::vector<Wand> wands;
  for (const auto* f : used) {
    Vec3 A, B;
    if (!triangulatePair(rig, *f, A, B)) { A = Vec3(0, 0, 3) + Vec3::UnitX(); B = Vec3(0, 0, 3); }
    wands.push_back({0.5 * (A + B), (A - B).normalized()});
  }
  res.initial_rms_px = std::sqrt(totalCost(rig, wands, o.led_distance_m, used) / (4.0 * double(used.size())));
  bundleAdjust(rig, wands, o.led_distance_m, used, o.max_refine_iterations);

  double sl = 0, sr = 0, sd = 0;
  for (size_t i = 0; i < used.size(); ++i) {
    const Vec8 r = wandResidual(rig, wands[i], o.led_distance_m, *used[i]);
    sr += r.head<4>().squaredNorm();
    sl += r.tail<4>().squaredNorm();
    res.frames.push_back({used[i]->left_source + " + " + used[i]->right_source, std::sqrt(r.squaredNorm() / 4.0)});
    Vec3 A, B;
    if (triangulatePair(rig, *used[i], A, B)) sd += std::pow((A - B).norm() - o.led_distance_m, 2);
  }
  const double n = double(used.size());
  res.rms_left_px = std::sqrt(sl / (2 * n));
  res.rms_right_px = std::sqrt(sr / (2 * n));
  res.led_distance_rms_m = std::sqrt(sd / n);
  res.rig = rig;
  res.baseline_m = rig.baseline();
  res.frames_used = int(used.size());
  return res;
}

Expected<DetectedWandFrames> detectWandFrames(const std::vector<std::string>& left_files,
                                              const std::vector<std::string>& right_files,
                                              const WandDetectionOptions& o) {
  if (left_files.size() != right_files.size())
    return makeError("wand image lists differ in length: " + std::to_string(left_files.size()) +
                     " left, " + std::to_string(right_files.size()) + " right");
  DetectedWandFrames out;
  for (size_t i = 0; i < left_files.size(); ++i) {
    const cv::Mat gl = cv::imread(left_files[i], cv::IMREAD_GRAYSCALE);
    if (gl.empty()) return makeError(left_files[i] + ": cannot read the image (missing or not an image)");
    const cv::Mat gr = cv::imread(right_files[i], cv::IMREAD_GRAYSCALE);
    if (gr.empty()) return makeError(right_files[i] + ": cannot read the image (missing or not an image)");
    auto l = detectWandBlobs(gl, left_files[i], o);
    auto r = detectWandBlobs(gr, right_files[i], o);
    if (l && r) out.frames.push_back({left_files[i], right_files[i], *l, *r});
    else out.skipped.push_back({left_files[i] + " + " + right_files[i], !l ? l.message() : r.message()});
  }
  return out;
}

}  // namespace pm::calib
