#include "engine/tracking/motion_estimator.h"

#include <string>

namespace pm {

Expected<RigidTransform> estimateMotion(const Points3& from, const Points3& to, MotionMethod method) {
  if (from.cols() != to.cols())
    return makeError("motion estimation: " + std::to_string(from.cols()) + " vs " +
                     std::to_string(to.cols()) + " MFs");
  std::vector<long> keep;
  for (long i = 0; i < from.cols(); ++i)
    if (from.col(i).allFinite() && to.col(i).allFinite()) keep.push_back(i);
  if (long(keep.size()) == from.cols()) return estimateRigidMotion(from, to, method);
  Points3 a(3, long(keep.size())), b(3, long(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) {
    a.col(long(k)) = from.col(keep[k]);
    b.col(long(k)) = to.col(keep[k]);
  }
  return estimateRigidMotion(a, b, method);
}

}  // namespace pm
