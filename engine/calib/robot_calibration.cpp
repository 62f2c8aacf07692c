#include "engine/calib/robot_calibration.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "engine/calib/opencv_conversions.h"
#include "engine/geometry/epipolar.h"
#include "engine/geometry/rigid_motion.h"
#include "engine/geometry/triangulation.h"

namespace pm::calib {

Points3 boardModelInTool(const BoardSpec& b, double offset_m) {
  Points3 m(3, b.cornerCount());
  for (int r = 0; r < b.rows; ++r)
    for (int c = 0; c < b.cols; ++c)
      m.col(r * b.cols + c) << (c - 0.5 * (b.cols - 1)) * b.square_m,
          (r - 0.5 * (b.rows - 1)) * b.square_m, offset_m;
  return m;
}

TransformError compareTransforms(const RigidTransform& e, const RigidTransform& t) {
  return {rotationAngle(e.R * t.R.transpose()) * 180.0 / M_PI, (e.t - t.t).norm()};
}

namespace {

Points3 reversed(const Points3& p) { return p.rowwise().reverse(); }

double transformDistance(const RigidTransform& a, const RigidTransform& b) {
  // 1 degree ~ 1 cm: both kinds of disagreement count, neither dominates.
  return rotationAngle(a.R * b.R.transpose()) * 180.0 / M_PI * 0.01 + (a.t - b.t).norm();
}

Mat3 projectToRotation(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace

Expected<RobotCalibrationResult> calibrateRobot(const StereoRig& rig,
                                                const std::vector<RobotPoseObservation>& obs,
                                                const RobotPoses& poses, const BoardSpec& board,
                                                const RobotCalibrationOptions& o) {
  if (int(obs.size()) < o.min_poses)
    return makeError("too few robot poses with the board seen in both views: " +
                     std::to_string(obs.size()) + ", at least " + std::to_string(o.min_poses) + " needed");
  const Mat3 F = rig.fundamental();
  const Points3 model = boardModelInTool(board, o.board_offset_m);
  const int n = board.cornerCount();
  RobotCalibrationResult res;

  // 1. Triangulate every pose's corners in CamR (Sampson twice, linear DLT).
  std::vector<Points3> cam(obs.size());
  double epi_before = 0, epi_after = 0, shift = 0;
  for (size_t k = 0; k < obs.size(); ++k) {
    if (!poses.count(obs[k].index))
      return makeError("robot pose file has no pose for image pair " + std::to_string(obs[k].index) +
                       " (" + obs[k].left.source + ")");
    cam[k].resize(3, n);
    for (int i = 0; i < n; ++i) {
      Vec2 xl = rig.left.undistort(Vec2(obs[k].left.corners[size_t(i)].x, obs[k].left.corners[size_t(i)].y));
      Vec2 xr = rig.right.undistort(Vec2(obs[k].right.corners[size_t(i)].x, obs[k].right.corners[size_t(i)].y));
      const Vec2 xl0 = xl, xr0 = xr;
      epi_before += std::abs(epipolarResidual(F, xl, xr));
      sampsonCorrect(F, xl, xr, o.sampson_iterations);
      epi_after += std::abs(epipolarResidual(F, xl, xr));
      shift += 0.5 * ((xl - xl0).norm() + (xr - xr0).norm());
      auto X = triangulate(rig, xl, xr, o.triangulation);
      if (!X) return makeError(obs[k].left.source + ": corner " + std::to_string(i) + ": " + X.message());
      cam[k].col(i) = *X;
    }
  }
  const double total = double(obs.size()) * n;
  res.epipolar_residual_before = epi_before / total;
  res.epipolar_residual_after = epi_after / total;
  res.sampson_shift_px = shift / total;

  // 2. Corner order vs the model: a board with cols != rows has a 180-degree ambiguity in its
  //    detected order, and both orders fit a rigid motion equally well. The right order is the
  //    one that makes the per-pose CamR -> base transforms agree across poses.
  std::vector<RigidTransform> T[2];
  for (size_t k = 0; k < obs.size(); ++k) {
    const RigidTransform& fk = poses.at(obs[k].index);
    for (int flip = 0; flip < 2; ++flip) {
      auto t = estimateRigidArun(cam[k], fk.applyAll(flip ? reversed(model) : model));
      if (!t) return makeError(obs[k].left.source + ": " + t.message());
      T[flip].push_back(*t);
    }
  }
  std::vector<int> best_choice;
  double best_spread = 1e300;
  for (int c0 = 0; c0 < 2; ++c0) {
    std::vector<int> choice(obs.size(), 0);
    choice[0] = c0;
    double spread = 0;
    for (size_t k = 1; k < obs.size(); ++k) {
      const double d0 = transformDistance(T[0][k], T[c0][0]);
      const double d1 = transformDistance(T[1][k], T[c0][0]);
      choice[k] = d1 < d0 ? 1 : 0;
      spread += std::min(d0, d1);
    }
    if (spread < best_spread) { best_spread = spread; best_choice = choice; }
  }
  Points3 all_cam(3, long(total)), all_base(3, long(total));
  std::vector<RigidTransform> per_pose;
  for (size_t k = 0; k < obs.size(); ++k) {
    const int flip = best_choice[k];
    if (flip) res.flipped_poses.push_back(obs[k].index);
    const Points3 base = poses.at(obs[k].index).applyAll(flip ? reversed(model) : model);
    all_cam.middleCols(long(k) * n, n) = cam[k];
    all_base.middleCols(long(k) * n, n) = base;
    per_pose.push_back(T[flip][k]);
    res.per_pose_rms_m.push_back(axisErrors<3>(T[flip][k].applyAll(cam[k]), base).rmse_norm);
  }

  // 3. Arun on the amalgamated set (the thesis's choice).
  auto arun = estimateRigidArun(all_cam, all_base);
  if (!arun) return makeError("robot calibration: " + arun.message());
  res.arun = {"arun_amalgamated", *arun, axisErrors<3>(arun->applyAll(all_cam), all_base)};

  // 4. Average of the per-pose transforms (chordal mean of the rotations).
  Mat3 Rsum = Mat3::Zero();
  Vec3 tsum = Vec3::Zero();
  for (const auto& t : per_pose) { Rsum += t.R; tsum += t.t; }
  RigidTransform avg{projectToRotation(Rsum), tsum / double(per_pose.size())};
  res.average = {"per_pose_average", avg, axisErrors<3>(avg.applyAll(all_cam), all_base)};

  // 5. OpenCV's robot-world/hand-eye (AX = ZB) on monocular CamR board poses:
  //    camera ~ board, world ~ CamR, gripper ~ tool, base ~ base (see the header).
  std::vector<cv::Mat> R_w2c, t_w2c, R_b2g, t_b2g;
  std::vector<cv::Point3f> model_cv;
  for (int i = 0; i < n; ++i) model_cv.emplace_back(float(model(0, i)), float(model(1, i)), float(model(2, i)));
  for (size_t k = 0; k < obs.size(); ++k) {
    std::vector<cv::Point2f> corners = obs[k].right.corners;
    if (best_choice[k]) std::reverse(corners.begin(), corners.end());
    cv::Mat rvec, tvec;
    cv::solvePnP(model_cv, corners, cameraMatrix(rig.right), distortionVector(rig.right), rvec, tvec,
                 false, cv::SOLVEPNP_ITERATIVE);
    const RigidTransform board_to_camR = fromRodrigues(rvec, tvec);  // "tool-model" -> CamR
    const RigidTransform camR_to_board = board_to_camR.inverse();
    const RigidTransform base_to_tool = poses.at(obs[k].index).inverse();
    R_w2c.push_back(toCv(camR_to_board.R));
    t_w2c.push_back(toCv(camR_to_board.t));
    R_b2g.push_back(toCv(base_to_tool.R));
    t_b2g.push_back(toCv(base_to_tool.t));
  }
  cv::Mat R_b2w, t_b2w, R_g2c, t_g2c;
  cv::calibrateRobotWorldHandEye(R_w2c, t_w2c, R_b2g, t_b2g, R_b2w, t_b2w, R_g2c, t_g2c,
                                 cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH);
  const RigidTransform base_to_camR{toMat3(R_b2w), toVec3(t_b2w)};
  const RigidTransform cv_est = base_to_camR.inverse();
  res.opencv = {"opencv_shah", cv_est, axisErrors<3>(cv_est.applyAll(all_cam), all_base)};

  // 6. Reprojection refinement of base -> CamR.
  {
    // all_base is already in the detected order (the model was reversed for flipped poses).
    std::vector<std::vector<cv::Point2f>> cl(obs.size()), cr(obs.size());
    for (size_t k = 0; k < obs.size(); ++k) {
      cl[k] = obs[k].left.corners;
      cr[k] = obs[k].right.corners;
    }
    // Residuals in pixels of every FK corner in both images for a base -> CamR transform.
    auto residuals = [&](const RigidTransform& b2c) {
      Eigen::VectorXd r(long(4 * total));
      long j = 0;
      for (size_t k = 0; k < obs.size(); ++k)
        for (int i = 0; i < n; ++i) {
          const Vec3 Xc = b2c.apply(all_base.col(long(k) * n + i));
          const Vec2 pr = rig.right.project(Xc), pl = rig.left.project(rig.right_to_left.apply(Xc));
          r.segment<2>(j) = pr - Vec2(cr[k][size_t(i)].x, cr[k][size_t(i)].y);
          r.segment<2>(j + 2) = pl - Vec2(cl[k][size_t(i)].x, cl[k][size_t(i)].y);
          j += 4;
        }
      return r;
    };
    auto perturb = [](const RigidTransform& T, const Eigen::Matrix<double, 6, 1>& g) {
      const double a = g.head<3>().norm();
      const Mat3 dR = a > 0 ? Eigen::AngleAxisd(a, g.head<3>() / a).toRotationMatrix() : Mat3::Identity();
      return RigidTransform{dR * T.R, dR * T.t + g.tail<3>()};
    };
    RigidTransform b2c = arun->inverse();
    Eigen::VectorXd r = residuals(b2c);
    res.arun_rms_px = std::sqrt(r.squaredNorm() / double(2 * total));
    if (o.refine_reprojection) {
      double cost = r.squaredNorm(), lambda = 1e-3;
      for (int it = 0; it < o.max_refine_iterations; ++it) {
        Eigen::MatrixXd J(r.size(), 6);
        for (int q = 0; q < 6; ++q) {
          Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
          g(q) = 1e-7;
          J.col(q) = (residuals(perturb(b2c, g)) - r) / 1e-7;
        }
        const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
        const Eigen::Matrix<double, 6, 1> Jtr = J.transpose() * r;
        bool improved = false;
        for (int tries = 0; tries < 8 && !improved; ++tries) {
          Eigen::Matrix<double, 6, 6> A = JtJ;
          A.diagonal() *= 1 + lambda;
          const RigidTransform trial = perturb(b2c, -A.ldlt().solve(Jtr));
          const Eigen::VectorXd rt = residuals(trial);
          if (rt.squaredNorm() < cost) {
            const double gain = (cost - rt.squaredNorm()) / cost;
            b2c = trial; r = rt; cost = rt.squaredNorm(); lambda /= 10; improved = true;
            if (gain < 1e-12) it = o.max_refine_iterations;
          } else {
            lambda *= 10;
          }
        }
        if (!improved) break;
      }
      const RigidTransform c2b = b2c.inverse();
      res.refined = {"arun_refined_reprojection", c2b, axisErrors<3>(c2b.applyAll(all_cam), all_base)};
      res.refined_rms_px = std::sqrt(r.squaredNorm() / double(2 * total));
    }
  }

  res.poses_used = int(obs.size());
  res.points = long(total);
  return res;
}

}  // namespace pm::calib
