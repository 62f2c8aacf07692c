#pragma once
// Plain geometric data types shared by the whole engine.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pm {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat34 = Eigen::Matrix<double, 3, 4>;
using Points2 = Eigen::Matrix2Xd;  // one 2D point per column (pixels)
using Points3 = Eigen::Matrix3Xd;  // one 3D point per column (metres)

// X_to = R * X_from + t
struct RigidTransform {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();

  Vec3 apply(const Vec3& x) const { return R * x + t; }
  Points3 applyAll(const Points3& x) const { return (R * x).colwise() + t; }
  RigidTransform inverse() const { return {R.transpose(), -R.transpose() * t}; }
  // (this * other).apply(x) == this->apply(other.apply(x))
  RigidTransform operator*(const RigidTransform& other) const {
    return {R * other.R, R * other.t + t};
  }
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = R;
    m.topRightCorner<3, 1>() = t;
    return m;
  }
  static RigidTransform identity() { return {}; }
};

// Rotation angle of R in radians (0..pi).
double rotationAngle(const Mat3& R);

}  // namespace pm
