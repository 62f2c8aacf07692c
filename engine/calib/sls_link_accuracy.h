#pragma once
// How good an SLS <-> CamR link is against known answers (the simulator's truth): issue 6's
// acceptance measure and its breakdown into the link's own error and its two inputs' errors.
//
// Table 6.1's measure (SlsLinkResult::transfer_errors) compares the transferred SLS MFs with the
// SSPME's own re-initialized MFs: it is the fit's RESIDUAL, not its accuracy. The rigid part of
// the SSPME MFs' error (what the link inherits) leaves no residual at all, so the residual can be
// small while the link is off (door-all seed 3: residual Z 1.1 mm, transferred MFs vs truth
// 3.5 mm) and large while it is good.

#include "engine/core/expected.h"
#include "engine/geometry/error_measures.h"
#include "engine/geometry/types.h"

namespace pm::calib {

struct SlsLinkTruth {
  RigidTransform sls_left_to_camR;  // truth/transforms.json (the panel at its init pose)
  Points3 mf_sls_left;              // truth/sls.json mf_3d: the MFs in the SLS left frame
  Points3 mf_camR;                  // truth/init.json mf_3d: the MFs in CamR at the init pose
};

struct SlsLinkAccuracy {
  // Q_est * (SLS MFs as measured) vs the true CamR MFs: issue 6's "RMSE of the transferred MFs",
  // what a defect located by the SLS near an MF would be off by in CamR.
  AxisErrors<3> transferred;
  // Q_est * (true SLS MFs) vs the true CamR MFs: the transform's own error where the MFs are.
  AxisErrors<3> link_at_mfs;
  // The inputs vs truth: the SLS MFs in CamR axes (rotated by the true link), the SSPME MFs.
  AxisErrors<3> sls_mfs;
  AxisErrors<3> sspme_mfs;
  // Table 6.1: Q_est * (SLS MFs) vs the SSPME MFs (the fit's residual; see above).
  AxisErrors<3> fit_residual;
};

// All clouds 3 x N_MF in click order; NaN columns in the measured clouds (MFs left out of the
// link) are skipped by every measure. Errors: column counts that differ, non-finite truth.
Expected<SlsLinkAccuracy> slsLinkAccuracy(const RigidTransform& sls_left_to_camR, const Points3& mf_sls_left,
                                          const Points3& mf_camR, const SlsLinkTruth& truth);

}  // namespace pm::calib
