#pragma once
// The panel's velocity from its arrival (MotionPriorOptions::seed_from_arrival): object
// detection's arrival rule fits the MF pattern's image offset over the frames before detection
// (ArrivalTrajectory, offset = a + b t + A u per view), and a rigid panel translating at V moves
// MF i in a view at J_v(X_i) V (J_v: the view's projection Jacobian at the MF's 3D point). The
// fitted b of a view is the MFs' mean image velocity over the fitted frames, so V is the weighted
// least-squares solution of mean_i J_v(X_i) V = b_v over both views (4 equations, 3 unknowns),
// the Jacobians at the MFs' place in the middle of the span, with the covariance of the two fits'
// standard errors. Lateral to the cameras V is fixed by both views' b; its depth
// only by their difference (the disparity rate), so the depth component is the least precise
// (door-all at 0.5 Hz, 3 arrival frames: ~2.5 mm/s, against ~0.3 mm/s laterally).

#include "engine/geometry/stereo_rig.h"
#include "engine/geometry/types.h"
#include "engine/tracking/arrival_trajectory.h"

namespace pm {

struct ArrivalVelocity {
  bool valid = false;
  Vec3 velocity = Vec3::Zero();    // m/s, CamR
  Mat3 covariance = Mat3::Zero();  // (m/s)^2
  double span_s = 0.0;             // the arrival frames' time span it was measured over (s)
};

// `cloud`: the MFs at the end of the span, the detection frame (CamR, metres; non-finite columns
// are skipped);
// `approach`: the arrival trajectory's fit there. Invalid when the approach is not valid, its
// span is not positive, no MF is finite, or the velocity is not determined.
ArrivalVelocity arrivalVelocity(const StereoRig& rig, const Points3& cloud, const ClosestApproach& approach);

}  // namespace pm
