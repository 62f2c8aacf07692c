#pragma once
// Motion of the panel between two frames from its matched 3D MF clouds (thesis 5.3): Arun's
// SVD method by default, Kuang & Liu's as the alternative (engine/geometry/rigid_motion.h).
// Columns with a NaN in either cloud are left out (plain-LK mode loses MFs).

#include "engine/core/expected.h"
#include "engine/geometry/rigid_motion.h"

namespace pm {

// X_to = R X_from + T, least squares over the MFs finite in both clouds (at least 3).
Expected<RigidTransform> estimateMotion(const Points3& from, const Points3& to, MotionMethod method);

}  // namespace pm
