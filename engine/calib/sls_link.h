#pragma once
// SLS <-> CamR inter-calibration on-line, for every panel (thesis 6.2.2): the MFs seen by the
// SLS stereo pair give a 3D cloud in the SLS left frame (CamL_SL); the SSPME's re-initialized
// MFs give the same points in CamR; Arun on the two matched clouds gives Q_CamLSL/CamR, and
// the MFs transferred with it are compared with the re-initialized ones (eq. 6.3, Table 6.1).
// The thesis's alternative (6.3, after Table 6.2): both clouds in the normalized space S_N,
// the CamR set de-rotated with the full-set rotation, displacement residuals (eq. 5.7), and a
// new transform from the three non-collinear MFs with the smallest residuals.

#include <vector>

#include "engine/core/expected.h"
#include "engine/geometry/error_measures.h"
#include "engine/geometry/stereo_rig.h"

namespace pm::calib {

struct SlsLinkOptions {
  int sampson_iterations = 2;  // as for every stereo match in the thesis (5.4.2.1)
  // Three-point variant: a triple is usable when its triangle's area in S_N is at least this
  // fraction of the largest triangle's area of the whole set (rejects near-collinear triples).
  double min_triangle_area_fraction = 0.1;
};

struct SlsLinkResult {
  RigidTransform sls_left_to_camR;     // Q_CamLSL/CamR: X_CamR = Q * X_SLS
  AxisErrors<3> transfer_errors;       // Q * MF_SLS vs MF_CamR (Table 6.1's measures)
  std::vector<int> points_used;        // indices of the MFs the transform was computed from
  double elapsed_ms = 0.0;
};

// The core: two matched clouds (column i is the same MF in both). Needs >= 3 non-collinear MFs.
Expected<SlsLinkResult> estimateSlsLink(const Points3& mf_sls_left, const Points3& mf_camR);
Expected<SlsLinkResult> estimateSlsLinkThreePoint(const Points3& mf_sls_left, const Points3& mf_camR,
                                                  const SlsLinkOptions& options = {});

// The SLS 2D -> 3D step: distorted MF pixels in the SLS left/right images (matched by column)
// to 3D points in the SLS left frame: undistort, Sampson, linear triangulation with the SLS rig.
// The SLS rig follows StereoRig's convention (its right camera is the rig's world frame), so
// the result is moved into the SLS left camera's frame with right_to_left.
Expected<Points3> triangulateSlsMfs(const StereoRig& sls, const Points2& left_px,
                                    const Points2& right_px, const SlsLinkOptions& options = {});

}  // namespace pm::calib
