#pragma once
// The start frame's MF noise for the start-model fusion, per panel type (our addition; option
// FineSupervisionOptions::start_fusion_noise_from_setup in tracking_options.h).
// fine.start_fusion_start_view_sigma_px / _disparity_sigma_px were measured against truth on the
// door, whose MFs are interior corners: re-initialization refines them as the set-up did
// (cornerSubPix, then the stereo corners), so the two differ by fresh image noise only. Another
// panel type's MFs may be fitted at set-up by models re-initialization does not run (holes,
// silhouette vertices: the 30 ms budget), and cornerSubPix errs on them by a fixed amount per MF
// (the fender: 0.6-0.8 px per view against the door's 0.38). That part is measured on the
// panel type's own set-up frames: re-initialization on the init frames, at the set-up pose,
// where the set-up's MFs are the reference; it adds in quadrature (independent errors) to the
// door's figures, which stay the floor (for the door it is ~0: the same refinement on the same
// pixels). The offset is a property of the set-up (its frames, MFs, rig and the panel type's
// re-initialization options), so the set-up measures it once (~23 ms) and stores it.

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/events.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/setup_options.h"
#include "engine/tracking/start_model_fusion.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

struct StartNoiseEstimate {
  StereoPointNoise noise;           // floor (+) the measured offsets, in quadrature
  double offset_view_px = 0.0;      // RMS per image axis and view of re-init minus set-up MF
  double offset_disparity_px = 0.0; // RMS per image axis of that difference, left minus right
  int mfs = 0;                      // MFs re-initialized from a match in both views
};

// Re-initializes on `init`'s own frames with `reinit` and compares with its MFs; MFs it had to
// predict (no accepted match) are left out. Never fails: a failed re-initialization is recorded
// in the result's `failure`. The set-up controller (apps/station/setup_session.h) measures it
// once and stores it in the initialization folder (InitializationData::setup_reinit_offset).
SetupReinitOffset measureSetupReinitOffset(const InitializationData& init, const StereoRig& rig,
                                           const ReinitializationOptions& reinit);

// The start noise of that offset over `floor`; fails (with the offset's failure) when it failed.
Expected<StartNoiseEstimate> startNoiseFromOffset(const SetupReinitOffset& offset, const StereoPointNoise& floor);

// measureSetupReinitOffset, then startNoiseFromOffset.
Expected<StartNoiseEstimate> estimateStartNoiseAtSetupPose(const InitializationData& init, const StereoRig& rig,
                                                           const ReinitializationOptions& reinit,
                                                           const StereoPointNoise& floor);

// FineSupervisionOptions::start_fusion_noise_from_setup as the track pipeline applies it: sets
// `fine`'s start-frame noise figures from the offset the set-up stored in `init` (its current
// figures are the floor; kept where the measurement failed) and returns the "start_noise" event
// that reports it. A folder written before the set-up stored it: measured here, as the set-up
// would have (`rig`, `reinit`), and the event says so.
SupervisionEvent applyStartNoiseFromSetup(const InitializationData& init, const StereoRig& rig,
                                          const ReinitializationOptions& reinit, FineSupervisionOptions& fine);

}  // namespace pm
