#pragma once
// Scoring a tracking result against the simulator's ground truth (thesis 5.5, Table 5.1 measures:
// maximum absolute error and RMSE per axis, via axisErrors). Frames are matched by index; only
// frames the tracker produced MFs for (re-initialized or tracked) are scored.

#include <optional>
#include <vector>

#include "engine/core/expected.h"
#include "engine/dataset/truth.h"
#include "engine/geometry/error_measures.h"
#include "engine/tracking/track_result.h"

namespace pm {

struct MfErrors2D {
  AxisErrors<2> visible;  // MFs truth marks visible in that view
  AxisErrors<2> hidden;   // MFs behind an occluder (their position is extrapolated)
};

struct EvaluationReport {
  int frames_scored = 0;            // frames with MFs and a truth frame
  int mf_count = 0;
  int min_mf_count = 0;             // fewest MFs present in both views in a scored frame
  int lost_mf_frames = 0;           // (frame, MF) pairs with no position
  std::optional<int> detected_frame;
  MfErrors2D left, right, both;     // pixels
  double last_frame_visible_max_px = 0.0;  // drift criterion: max visible error, last frame
  // Tracker-only drift: growth of each MF's 2D error (both views) since the first scored frame
  // (the re-initialization), which removes the set-up/re-initialization offset.
  AxisErrors<2> drift;
  AxisErrors<3> mf_3d;              // metres, CamR
  // Inter-frame translation of the panel: where the estimated vs the true motion moves the true
  // previous MF centroid (independent of where CamR's origin is; T itself mixes in the rotation
  // times the ~3 m to the panel).
  AxisErrors<3> translation;
  AxisErrors<3> motion_T;           // the raw T of the motion (previous -> current), metres
  AxisErrors<3> transfer;           // Table 5.1: est. motion applied to true previous MFs vs truth
  double rotation_rmse_deg = 0.0;   // angle of R_est R_true^T, RMS over frames
  int motions_scored = 0;
};

// Fails when no frame of the result has a truth frame, or MF counts disagree with the truth.
Expected<EvaluationReport> evaluateTrackResult(const TrackResult& result, const Truth& truth);

}  // namespace pm
