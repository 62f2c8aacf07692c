#pragma once
// Rigid motion between two matched 3D point clouds (thesis 5.3.2, Table 5.1).
// Arun, Huang & Blostein 1987 (SVD, with the reflection case handled as Umeyama does) is the
// default; Kuang & Liu's axis-angle method is the thesis's alternative.

#include "engine/core/expected.h"
#include "engine/geometry/types.h"

namespace pm {

enum class MotionMethod { Arun, KuangLiu };

// Rejects fewer than 3 points, non-finite values, mismatched sizes and (near-)collinear sets.
Status checkPointCloud(const Points3& cloud, const char* what);

// Least-squares (R, t) with to ≈ R * from + t.
Expected<RigidTransform> estimateRigidArun(const Points3& from, const Points3& to);
Expected<RigidTransform> estimateRigidKuangLiu(const Points3& from, const Points3& to);
Expected<RigidTransform> estimateRigidMotion(const Points3& from, const Points3& to,
                                             MotionMethod method);

// The screw motion m scaled to `steps` of its interval: rotation angle times steps about the same
// axis, translation times steps (first order: at the conveyor's <= 0.5 deg per frame the
// difference from composing m twice is (R - I) t, ~0.1 mm).
RigidTransform scaledMotion(const RigidTransform& m, double steps);

}  // namespace pm
