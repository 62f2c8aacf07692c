#pragma once
// Stereo correspondence of the MFs at initialization (thesis 4.2.1, 5.4.3.1): pyramidal LK from
// CamL's refined MFs into CamR (7 levels, 7x7, residual gate), the coarse validation gate with
// CamL's topology buffers (winning pair, correction, replenishment), then Shi-Tomasi refinement
// in CamR; and the fine-level step shared with re-initialization: Sampson's correction on ideal
// pixels, linear triangulation, corrected points mapped back to image pixels.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/events.h"
#include "engine/tracking/corner_model_fit.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct StereoCorrespondence {
  std::vector<Vec2> right;     // image pixels, one per CamL MF
  std::vector<bool> lk_valid;  // LK found it and passed the residual gate
  std::vector<bool> refined;   // a Shi-Tomasi corner was found in its 9x9 window
  // The point was refined around the gate's prediction (corrected or replenished, and not
  // restored to its LK match): CamL's topology carried across, no measurement of the MF.
  std::vector<bool> predicted;
  // The corner model's outcome per MF and the cornerSubPix point before it (RefinedMfs).
  std::vector<CornerModelStatus> model_status;
  std::vector<Vec2> corner_points;
  std::vector<double> model_sigma_px;
  // The CamR point each MF's refinement started from: the gated LK match of the CamL MF, or that
  // MF's own LK match where it was restored (lk_restored).
  std::vector<Vec2> matched;
  bool winner_found = false;
};

// With a rig and prediction.epipolar_plane the gate predicts on CamL's epipolar lines
// (stereo_gate_prediction.h); otherwise the thesis' translation.
// Fails when no winning pair exists AND some MF has no valid LK match (nothing to replenish from).
Expected<StereoCorrespondence> matchStereoMfs(const cv::Mat& left, const cv::Mat& right,
                                              const std::vector<Vec2>& mf_left,
                                              const LkOptions& lk, const CoarseGateOptions& gate,
                                              const MfRefinementOptions& refinement,
                                              std::vector<SupervisionEvent>* events,
                                              const StereoRig* rig = nullptr,
                                              double restore_epipolar_px = 0.0,
                                              const StereoGatePredictionOptions& prediction = {
                                                  .epipolar_plane = false});

struct CorrectedStereoMfs {
  std::vector<Vec2> left, right;  // Sampson-corrected, back in image pixels
  Points3 xyz;                    // CamR, metres
  double max_epipolar_before_px = 0.0;  // max of the two epipolar distances, ideal pixels
  double max_epipolar_after_px = 0.0;
};

// Fails when a point cannot be triangulated (e.g. behind a camera); names the MF.
Expected<CorrectedStereoMfs> correctAndTriangulate(const StereoRig& rig,
                                                   const std::vector<Vec2>& left,
                                                   const std::vector<Vec2>& right, int iterations);

}  // namespace pm
