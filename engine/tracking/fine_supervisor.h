#pragma once
// Fine-level supervision, thesis 5.4.2.2 (Fig. 5.7b): bounds LK's drift against the reference
// ("GT") MF structure of the first tracked frame.
//  1. Normalize the current and reference 3D clouds to S_N (centroid, mean distance sqrt 2).
//  2. Remove the rotation reference -> current (Arun on all MFs) from the current cloud.
//  3. L1 displacement residual per MF (eq. 5.7); drifted if > T_delta = 0.02.
//  4. >= 3 good MFs, non-degenerate (max distance > 1.5 D_min, max triangle area > 1.5 A_min of
//     the reference in S_N): fit (R, T) reference -> current on them (Arun) and re-project the
//     drifted MFs' reference points into both views.
//  5. Otherwise replenish all MFs from the best one (smallest residual) with the buffers of
//     relative displacements, Sampson + triangulation, and retry once; failing again, each
//     drifted MF is searched by VNC around its position (score > 0.8) or else placed relative to
//     the best MF.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/normalization.h"
#include "engine/geometry/pose_refinement.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/events.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

struct FineReference {
  Points3 cloud;                   // CamR, metres, at the reference frame
  NormalizedPoints<3> normalized;  // cloud in S_N
  double min_distance = 0.0;       // D_min: smallest distance between two MFs in S_N
  double min_area = 0.0;           // A_min: smallest triangle area of three MFs in S_N
  cv::Mat image_left, image_right; // grey reference frames (for VNC)
  std::vector<Vec2> mf_left, mf_right;
};

// Fails on fewer than 3 MFs, NaN points or a degenerate (collinear) cloud.
Expected<FineReference> makeFineReference(const Points3& cloud, const cv::Mat& image_left,
                                          const cv::Mat& image_right,
                                          const std::vector<Vec2>& mf_left,
                                          const std::vector<Vec2>& mf_right);

// Steps 1-3: eq. 5.7 per MF, after de-rotation. Fails on a cloud of another size or with NaNs.
Expected<std::vector<double>> displacementResiduals(const FineReference& ref, const Points3& cloud);

// The cardinality and non-collinearity test on the MFs `good` (indices), in S_N.
bool passesCardinalityAndCollinearity(const FineReference& ref, const std::vector<int>& good,
                                      const FineSupervisionOptions& options);

// The MF set being supervised (in/out): image pixels and CamR points, matched by MF index.
struct MfSet {
  std::vector<Vec2> mf_left, mf_right;
  Points3 mf_3d;
  // Per MF and view: LK measured the position this frame (not corrected, replenished or carried
  // from the other view by coarse supervision). Empty = all. See
  // FineSupervisionOptions::fit_measured_only and fit_one_view_mfs.
  std::vector<bool> measured_left, measured_right;
};

struct FineOutcome {
  std::vector<double> residual;    // of the last pass
  std::vector<bool> drifted;       // of the last pass
  int passes = 0;                  // residual evaluations (1, 2)
  std::string path;                // "fit", "fit_after_replenish", "vnc", "skipped"
  std::optional<RigidTransform> reference_to_current;  // the fit, when one was made
  // image_space_fit: the image observations' information about the fit (PoseRefinement::
  // information, prior excluded), zero when no fit was made.
  Matrix6 information = Matrix6::Zero();
};

// `current_left/right` are the grey frames (for VNC); `topology_*` the buffers of the previous
// frame (for replenishment). Events are appended. `prior` (optional; image_space_fit only) joins
// every re-projection fit of the pose (TrackingOptions::motion_prior).
FineOutcome superviseFine(const StereoRig& rig, const Mat3& F, const FineReference& ref,
                          const TopologyBuffers& topology_left,
                          const TopologyBuffers& topology_right, const cv::Mat& current_left,
                          const cv::Mat& current_right, const TrackingOptions& options, MfSet& set,
                          std::vector<SupervisionEvent>& events, const PosePrior* prior = nullptr);

}  // namespace pm
