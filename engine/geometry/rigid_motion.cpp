#include "engine/geometry/rigid_motion.h"

#include <Eigen/Geometry>

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace pm {
namespace {

// Below this ratio of the second to the first singular value of the centred cloud, the set is
// treated as collinear: its rotation about the line is undetermined.
constexpr double kCollinearRatio = 1e-6;

Status checkPair(const Points3& from, const Points3& to) {
  if (from.cols() != to.cols())
    return makeError("rigid motion: point clouds differ in size (" + std::to_string(from.cols()) +
                     " vs " + std::to_string(to.cols()) + ")");
  if (auto s = checkPointCloud(from, "source cloud"); !s) return s;
  return checkPointCloud(to, "target cloud");
}

}  // namespace

Status checkPointCloud(const Points3& cloud, const char* what) {
  if (cloud.cols() < 3)
    return makeError(std::string("rigid motion: ") + what + " has " +
                     std::to_string(cloud.cols()) + " points, at least 3 are needed");
  if (!cloud.allFinite())
    return makeError(std::string("rigid motion: ") + what + " contains NaN or infinite values");
  const Points3 centred = cloud.colwise() - cloud.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(centred * centred.transpose());
  const Vec3 sv = svd.singularValues().cwiseSqrt();
  if (!(sv(0) > 0) || sv(1) < kCollinearRatio * sv(0))
    return makeError(std::string("rigid motion: ") + what +
                     " is degenerate (all points coincide or lie on one line)");
  return {};
}

Expected<RigidTransform> estimateRigidArun(const Points3& from, const Points3& to) {
  if (auto s = checkPair(from, to); !s) return s.error();
  const Vec3 cf = from.rowwise().mean();
  const Vec3 ct = to.rowwise().mean();
  const Mat3 H = (from.colwise() - cf) * (to.colwise() - ct).transpose();
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Reflection case (Arun et al. section IV, Umeyama 1991): flip the axis of the smallest
  // singular value so that det(R) = +1.
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  RigidTransform out;
  out.R = svd.matrixV() * D * svd.matrixU().transpose();
  out.t = ct - out.R * cf;
  return out;
}

Expected<RigidTransform> estimateRigidKuangLiu(const Points3& from, const Points3& to) {
  if (auto s = checkPair(from, to); !s) return s.error();
  const Vec3 cf = from.rowwise().mean();
  const Vec3 ct = to.rowwise().mean();
  const Points3 p = from.colwise() - cf;
  const Points3 q = to.colwise() - ct;
  // The increments q_i - p_i of a rotated cloud are perpendicular to the rotation axis.
  const Points3 d = q - p;
  const Mat3 M = d * d.transpose();
  RigidTransform out;
  const double scale = p.squaredNorm();
  if (M.trace() <= 1e-24 * scale) {  // no measurable rotation
    out.t = ct - cf;
    return out;
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
  const Vec3 n = eig.eigenvectors().col(0).normalized();
  double sin_sum = 0.0, cos_sum = 0.0;
  for (long i = 0; i < p.cols(); ++i) {
    const Vec3 pp = p.col(i) - n * n.dot(p.col(i));
    const Vec3 qp = q.col(i) - n * n.dot(q.col(i));
    sin_sum += n.dot(pp.cross(qp));
    cos_sum += pp.dot(qp);
  }
  const double angle = std::atan2(sin_sum, cos_sum);
  out.R = Eigen::AngleAxisd(angle, n).toRotationMatrix();
  out.t = ct - out.R * cf;
  return out;
}

Expected<RigidTransform> estimateRigidMotion(const Points3& from, const Points3& to,
                                             MotionMethod method) {
  return method == MotionMethod::Arun ? estimateRigidArun(from, to)
                                      : estimateRigidKuangLiu(from, to);
}

RigidTransform scaledMotion(const RigidTransform& m, double steps) {
  const Eigen::AngleAxisd aa(m.R);
  return {Eigen::AngleAxisd(aa.angle() * steps, aa.axis()).toRotationMatrix(), m.t * steps};
}

}  // namespace pm
