#pragma once
// Every threshold of the per-frame tracking controller (thesis 4.4, 5.2-5.4), one named field
// each, with the section it comes from. Defaults are the thesis values.

#include "engine/geometry/rigid_motion.h"
#include "engine/geometry/triangulation.h"

namespace pm {

// Pyramidal Lucas-Kanade (Bouguet) between successive frames of one view, thesis 4.4.1.
// (setup_options.h has its own LkOptions for the stereo and registration passes.)
struct TrackingLkOptions {
  int pyramid_levels = 7;          // 4.4.1 / 4.2: 7 pyramid levels (OpenCV maxLevel = 6)
  int window_px = 7;               // 4.4.1: 7x7 integration window
  // T_residual_LK (4.4.1): an MF whose LK residual exceeds it is lost. Same measure as set-up
  // (setup_options.h): the SUM of absolute intensity differences over the 7x7 window (OpenCV's
  // mean L1 error times the window area), i.e. 7.1 grey levels per pixel on average.
  double residual_gate = 350.0;
  int max_iterations = 30;         // per level (OpenCV default; not in the thesis)
  double epsilon_px = 0.01;        // per-level convergence (OpenCV default; not in the thesis)
  // Go beyond the thesis: start LK at the position predicted by the previous inter-frame motion
  // (supervised mode only). Keeps LK's search short at low frame rates.
  bool predict_from_previous_motion = true;
  // Our addition (supervised mode only; lk_brightness_change.h): after pyramidal LK, each MF's
  // 7x7 window is refitted at full resolution with a brightness offset or gain; that fit replaces
  // LK's (and its residual goes through the residual gate) only where (1) in each view the SSD
  // drop passes a likelihood-ratio test at the sensor noise, drop > brightness_change_chi2 x 2
  // noise_sigma_grey^2 (2 sigma^2: the difference of two noisy frames), and (2) CamL and CamR see
  // the same change within sqrt(brightness_change_chi2) standard errors (an occluder does not).
  // door-light seed 1, per frame from the true MFs: plain LK errs up to 1.5-2.2 px where the
  // lighting moves a window's mean by 5-11 grey levels, the fit 0.02-0.6 px.
  bool brightness_change = true;
  // Sensor noise, grey levels (the simulator's noise.sigma default, docs/simulator.md; the ~0.2 px
  // LK error of issue 5 assumes it). A real SSPME: the std of two frames of a still scene / sqrt 2.
  double noise_sigma_grey = 2.0;
  // Chi-square, 1 degree of freedom, 0.1 % false-alarm rate (3.29 standard errors): noise alone
  // passes either test once in a thousand windows.
  double brightness_change_chi2 = 10.83;
  // The fit corrects LK's bias; one that moves the window by more than half LK's 7x7 window no
  // longer matches the content LK matched, so it is not used.
  double brightness_change_max_shift_px = 3.0;
  // Alternative (off; brightness_change is the default answer to lighting changes): LK runs on
  // gain/offset-normalized frames, (I - mean) / max(std, floor) over a normalize_window_px square,
  // re-centred on grey 128 at normalize_scale grey levels per std. Why it is not the default:
  // the normalization is a band-pass that removes all structure coarser than its window, so the
  // upper levels of the 7-level pyramid hold amplified noise, and OpenCV's LK iterates at every
  // level even from a good initial guess. From the true MFs on door-clean seed 1 (21 px window),
  // 12 of 400 frame-to-frame tracks end on the neighbouring flange corner (21 px) or diverge
  // (230-320 px), raw LK none; its residuals are 2-4x the raw ones, so the 350 gate rejects good
  // tracks. On door-all seed 2's first tracked frame (7 MFs hidden, no previous motion) that lost
  // every visible MF: 30.7 px. 0 = raw intensities (the thesis).
  int normalize_window_px = 0;
  double normalize_floor_grey = 8.0;  // std floor: flat windows are not amplified to noise
  double normalize_scale = 32.0;   // +-4 std fit in 8 bits
};

// Coarse-level supervision, thesis 5.4.1 (Fig. 5.3).
struct CoarseSupervisionOptions {
  double distance_tolerance_px = 2.0;      // test 1: |d_ij - D_ij| <= 2 px
  double displacement_tolerance_px = 2.0;  // test 2: |dx_ij - DX_ij|, |dy_ij - DY_ij| <= 2 px
  double flow_tolerance_px = 2.0;          // test 3: |flow_i - flow_j| <= 2 px in x and in y
  // 5.4.1: with a winner in one view only, its flow is carried to the other view.
  bool cross_view_extrapolation = true;
  // 5.4.1: with no winner in either view, the previous frame's motion is reused.
  bool previous_motion_fallback = true;
  // The thesis stops at the first pair passing the three tests. With `most_support` we test every
  // pair and keep the one whose flow the most other MFs share (a pair of MFs caught together by a
  // moving occluder passes the three tests too, but rarely has the majority behind it).
  bool most_support = true;
};

// Fine-level supervision, thesis 5.4.2.2 (Fig. 5.7b).
struct FineSupervisionOptions {
  double drift_threshold = 0.02;   // T_delta: L1 displacement residual in S_N (eq. 5.7)
  // cardinality test: >= 3 MFs with residual <= T_delta (and, with fit_one_view_mfs, >= 2 x 3
  // view observations, what 3 MFs seen in both views give)
  int min_good_mfs = 3;
  double min_distance_factor = 1.5;  // non-degeneracy: max distance > 1.5 * D_min of the reference
  double min_area_factor = 1.5;      // non-degeneracy: max triangle area > 1.5 * A_min
  int retries = 1;                 // replenish from the best MF and retry once (Fig. 5.7b)
  // The thesis re-projects the drifted MFs only. With `reproject_all` (on by default, our
  // addition) the good MFs are moved onto the fitted rigid model too: LK's ~0.2 px per-step error
  // otherwise random-walks up to T_delta (~2 px laterally for the door) before the thesis rule
  // re-projects an MF. Measured: synthetic occluder test 2.5 px max with, 4.2 px without; on the
  // simulator scenarios the two are within ~0.4 px of each other (docs/results.md).
  bool reproject_all = true;
  // Our addition: the rigid fit uses only the good MFs that LK measured in both views this frame
  // (with fit_one_view_mfs, also those measured in one view, on that view) when they pass the
  // cardinality and collinearity test; MFs that coarse supervision corrected or replenished are
  // extrapolations of the winner's flow and carry no measurement.
  bool fit_measured_only = true;
  // Our addition (image_space_fit and fit_measured_only): an MF measured in one view only (hidden
  // in the other, or its position there carried by coarse supervision) still drives the fit with
  // its two residuals in that view (PoseObservations, pose_refinement.h), and is re-projected
  // from the fit in both views. Without it such an MF is left out, and when fewer than 3 MFs are
  // measured in both views the fit falls back to every MF, extrapolated positions included,
  // whose disparities are guesses: under an occluder the pose sinks in depth (door-all seed 3,
  // frames 10-11: 5-7 mm too close, then a 9.9 mm inter-frame translation error when the MFs
  // re-emerge). The tracking controller counts a one-view position as measured only when the
  // reference registration confirms it (reference.one_view_matches).
  bool fit_one_view_mfs = true;
  // Our addition: the drift test and the rigid fit in the images instead of in S_N. Eq. 5.7's
  // T_delta = 0.02 is ~3.5 mm of L1 displacement for the door (S_N scale ~5.7 per metre), below
  // the ~5-10 mm depth noise of triangulation at 3.1 m with a 0.445 m baseline, so on a clean run
  // most MFs were classed drifted and the fit rested on the 3 left over. With this on, the
  // reference cloud's pose is fitted to the MFs' CamL/CamR positions (Arun, then Gauss-Newton on
  // the re-projection error; engine/geometry/pose_refinement.h), and an MF is drifted when the
  // fitted model misses it by more than image_drift_px in either view.
  bool image_space_fit = true;
  // ~3x the ~0.35 px RMS of a good MF's model miss: LK's ~0.2 px per-frame error plus the
  // reference cloud's depth error seen from a slightly different viewpoint.
  double image_drift_px = 1.0;
  // Our addition: the rigid model of the MFs (the "GT" structure of 5.4.2.2) is the set-up's
  // cloud, triangulated on the installation engineer's verified init frames, instead of the
  // re-initialized first frame. Re-initialization on a frame where an occluder is moving in can
  // put visible MFs 13-17 px off (door-robot seed 1, CamL MFs 3 and 7); with the first frame as
  // the model those errors are part of the model and are never corrected. The first frame is
  // also checked against this model. Needs TrackingStart::setup_*; off = the first frame.
  bool setup_reference = true;
  // Our addition (image_space_fit only): when no 3 MFs agree with the fit of all MFs, the
  // consensus of all MF triples (fine_supervisor.cpp) picks the rigid pose most MFs agree with.
  bool consensus_fit = true;
  // Our addition (setup_reference only; start_model_fusion.h): the set-up cloud's depth errors
  // (~4 mm RMS, up to 7 mm) are invisible from the set-up's viewpoint but lateral on a panel that
  // arrives turned: door-rotated is 25 deg from the set-up pose, and with every MF re-projected
  // onto the set-up model (reproject_all) seed 1 tracked at 0.92 / 1.89 px (2D RMSE / max)
  // against plain LK's 0.26 / 0.79. Each start MF measured in both views is fused with its set-up
  // point (information-weighted, then the pose refitted; start_fusion_passes rounds) where the
  // set-up point, moved into the start frame, is predicted to err more in the images than the
  // start frame measures (start_fusion_start_view_sigma_px), and where the two estimates agree
  // (chi-square <= start_fusion_chi2). At the set-up's viewpoint (every scenario but a turned
  // arrival: predicted 0.26 px < 0.38) the model stays the set-up's, bit for bit.
  bool start_fusion = true;
  int start_fusion_passes = 3;  // fuse, refit the pose, fuse again from the set-up cloud: 3 rounds
  // Noise of the two estimates per view and of their disparity (px), measured against truth on
  // the door, seeds 1-3 and 4-5 of issue 5's scenarios (270 set-up MF views, 240 visible start
  // MF views, `panelmark track --no-supervision`): set-up 0.27 per view, 0.195 disparity (Z 3.7
  // mm RMS); start frame (re-initialization) 0.38 and 0.36 (Z 6.7 mm). The per-view errors are
  // mostly common to both views (the disparity errs less than sqrt 2 x one view).
  double start_fusion_setup_view_sigma_px = 0.27;       // set-up MF, per view (px)
  double start_fusion_setup_disparity_sigma_px = 0.2;   // set-up MF, disparity (px)
  double start_fusion_start_view_sigma_px = 0.38;       // start-frame MF, per view (px)
  double start_fusion_start_disparity_sigma_px = 0.36;  // start-frame MF, disparity (px)
  // Those start-frame figures are the door's, whose MFs re-initialization refines as the set-up
  // did. With this on (start_noise_estimate.h), the track pipeline adds in quadrature the RMS
  // offset (per view and in disparity) from the set-up's MFs of one re-initialization on the
  // panel type's own init frames, which the set-up measured and stored with the initialization
  // folder (a folder written before that: measured in the run): a panel type whose MFs the
  // set-up fits by models re-initialization does not run (the fender's holes and silhouette
  // vertices) gets its own, larger start noise; the door's figures stay the floor (offset ~0).
  bool start_fusion_noise_from_setup = true;
  // Chi-square, 3 degrees of freedom, 0.1 % false-alarm rate (the level of the brightness
  // check): a re-initialization disturbed by an occluder (door-robot seed 3 MF 3: 41 mm of
  // depth, chi2 58) keeps its set-up point.
  double start_fusion_chi2 = 16.27;
};

// Variance-normalized correlation with block-truncation masks, thesis 5.4.2.2 (Fig. 5.9).
struct VncOptions {
  int mask_window_px = 11;         // 11x11 block-truncation binary masks around the MF
  int search_px = 7;               // 7x7 candidate positions around the drifted MF
  double min_score = 0.8;          // accept the best candidate if its VNC score > 0.8
};

// Drift correction against the reference appearance (our addition; reference_registration.h,
// Matthews et al. 2004): after coarse supervision each MF's window in the reference frame is
// registered into the current frame from the supervised LK position (supervised mode only).
struct ReferenceRegistrationOptions {
  // On by default (supervised mode only): without it an offset the estimate took once, in
  // frames where an occluder left few MFs measured, is carried along by frame-to-frame LK
  // (door-all seeds 2 and 3 sat at -21 / -24 mm of Z; docs/estimator.md).
  bool enabled = true;
  // The window of the thesis' own reference-frame matching, VNC's 11x11 block-truncation window
  // (5.4.2.2): large enough to hold both edges of a flange corner.
  int window_px = 11;
  int max_iterations = 10;         // Gauss-Newton steps (shift + gain + offset) from LK's result
  double epsilon_px = 0.01;        // converged when a step is this small (LK's epsilon_px)
  // The registered window must correlate like the same surface: visible MFs of door-all seed 2
  // (lighting change, 5 deg turn since the set-up) matched at 0.92-0.98; an occluder across part
  // of the window (test_reference_registration) falls below it.
  double min_zncc = 0.9;
  // The correction may move an MF by at most half LK's 7x7 window (the same bound as set-up's
  // "corrected" test, stereo_initialization): farther, it no longer refines LK's match but
  // jumps to other content, e.g. the door's look-alike recess corners.
  double max_shift_px = 3.5;
  // A `reference_corrected` event is recorded when the correction moves an MF at least this far
  // (~2x LK's 0.2 px per-step error: smaller moves are LK's noise, not a decision worth showing).
  double event_min_shift_px = 0.5;
  // Fusion of the two measurements of a measured MF (referenceFusionGain): frame-to-frame LK
  // is precise per step but random-walks, the reference match does not drift but carries the
  // appearance change since the reference (viewpoint, lighting on the bevelled corners). Each
  // MF is a random walk of LK_step_sigma per frame observed by the match with match_sigma; the
  // MF moves toward its match by the steady-state Kalman gain (0.48 with these defaults).
  // lk_step_sigma_px: issue 5's figure for one 7x7 LK step on a 25-grey corner at sigma = 2.
  // match_sigma_px: measured, the match against the set-up's point (so the set-up's own error
  // excluded), RMS in x over all visible MFs of the tracked frames, seed 1: door-clean 0.19,
  // door-robot 0.19, door-light 0.29 px; door-all seed 2 0.62 px (lighting and a 5 deg turn).
  double lk_step_sigma_px = 0.2;  // LK's per-frame step error, px
  double match_sigma_px = 0.3;    // the reference match's error, px (measured)
  // Our addition: an MF fused into the model from the start frame (FineSupervisionOptions::
  // start_fusion, i.e. seen there from another viewpoint than at set-up) is registered against
  // its start-frame window instead of the set-up's. On a turned panel the bevelled corners'
  // faces are foreshortened and lit differently, which no 2D warp of the set-up window undoes:
  // door-rotated seed 1, against truth, the set-up window's matches sat 0.5-1.6 px off per MF
  // (the same in both views, so the both-views rule passes them; spread 0.1 px), the start
  // window's within 0.4 px.
  bool start_appearance = true;
  // An MF LK measured in one view only (lost or corrected in the other) whose match is accepted
  // in that view is corrected there alone and counts as a one-view measurement of the fine fit
  // (fine.fit_one_view_mfs); without the match it does not count: LK alone, in one view, follows
  // an occluder's edge as readily as the MF (door-all 10 fps seed 2, frame 205: three MFs hidden
  // in CamR tracked 2-5 px off onto the person). Off, or without fine.fit_one_view_mfs
  // (and image_space_fit, fit_measured_only): both views or neither, since a one-view
  // correction of an MF triangulated with the other view's extrapolation moves its disparity
  // (1 px is ~19 mm of depth at 3.1 m). MFs LK measured in both views, or in neither (one
  // re-emerging beside an occluder matches ~1 px off, test_tracking_controller), stay both or
  // neither.
  bool one_view_matches = true;
  // The registration's gain is a regression of the reference window on the current one, whose
  // noise dilutes it (gain = cov / (var + sigma^2) < 1); with the gain short, the shift that
  // minimizes the residual is pulled toward where the window holds more structure. Door MFs at
  // noise.sigma 6 (the registration started on the set-up's point carried by the truth; door-
  // clean seed 23, frames 10-20): 0.3-0.8 px toward the pattern's centre in every frame, the
  // pattern shrunk ~0.5%, which the fine fit reads as ~15 mm of depth; at sigma 2 it is
  // ~0.1 px. With this on, the current window's noise variance beyond the one the thresholds
  // assume (NoiseScaling::excess_variance_grey2, after the bilinear sampling's averaging) is
  // removed from the gain's normal equation (errors-in-variables: the gain's sum of squares and
  // its gradient lose m sigma^2 and gain m sigma^2). Nothing changes at or below that noise.
  bool gain_noise_correction = true;
};

// Our addition: a constant-velocity prior on the fine fit's pose (pose_refinement.h PosePrior).
// Thesis 6.4.2 predicts the panel from its last inter-frame motion because the sled moves at a
// relatively constant speed after acceleration and before deceleration, like a real conveyor
// (SPEC: a trapezoidal speed profile, straight, turned or curved). Where an occluder leaves few
// MFs measured in both views the image residuals fix the panel's depth and tilt poorly (door-all
// seed 12 frame 14: 4 MFs in both views, the pose 11.8 mm too deep); the prior holds those
// directions, and in the directions the MFs fix it is outweighed (Gaussian fusion: its share
// of the estimate is its information over the sum, per direction).
// The prediction: the screw motion between the last fitted pose and the one velocity_frames fits
// earlier, scaled to the elapsed time, applied to the last pose. Its covariance: the two poses'
// posterior covariances carried by the extrapolation, plus the process noise below, a standard
// deviation that grows linearly with the time since the last fitted pose.
struct MotionPriorOptions {
  bool enabled = true;  // supervised mode with image_space_fit only; needs the frames' capture times
  // A longer baseline averages the poses' noise out of the velocity (var ~ (1 + 1/N)^2 + 1/N^2
  // times one pose's, against 5 for N = 1) but lags a speed ramp by ~N/2 frame periods.
  int velocity_frames = 3;
  // One image residual's standard deviation: turns the fit's J^T J (px^2) into an information.
  // ~0.35 px RMS, a good MF's model miss (FineSupervisionOptions::image_drift_px's comment).
  double image_sigma_px = 0.35;
  // Along the panel's path: the sled's speed changes at its ramps (SPEC: up to 2.2 cm/s reached
  // in 4 s, ~5.5 mm/s^2), which the velocity, estimated ~velocity_frames / 2 periods back,
  // misses by a few mm/s at 0.5 Hz. The MFs fix this direction well (lateral to the cameras).
  double along_sigma_mm_per_s = 10.0;
  // Across the path: the rail guides the sled; only a change of its curvature (SPEC: curved
  // sections) or vibration moves the panel off the extrapolated path.
  double across_sigma_mm_per_s = 1.0;
  // Rotation: a straight or turned sled does not rotate the panel and a curve turns it at a
  // constant rate (its angle over its length); a speed ramp on a 30 deg curve changes that rate
  // by up to ~0.8 deg/s in 4 s, which a velocity estimated ~1.5 periods back misses by ~0.3
  // deg/s. Measured on door-clean seed 1 (every MF in both views): 0.1 deg/s moved MFs by up to
  // 0.76 mm against no prior, 0.3 deg/s by 0.46 mm (the prior's share in the tilt/depth
  // direction 0.45 -> 0.3), with the same door-all results (seeds 4, 5, 6, 12).
  double rotation_sigma_deg_per_s = 0.3;
  // Our addition: right after re-initialization the history holds one pose, so the first frame
  // has no prior and the next ones extrapolate a velocity from the frames just after it, which an
  // occluder often leaves with few MFs in both views (door-all seeds 3 and 6, frames 9-11: 3-5
  // MFs, the fitted depth 5-10 mm off, 7-12 mm inter-frame translation errors when the MFs
  // re-emerge). Object detection has measured the arriving panel's image velocity over the
  // frames before (ArrivalTrajectory; thesis 6.4.2's constant motion of the sled), which gives
  // its 3D velocity (arrival_velocity.h): the start pose moved back by that velocity over the
  // arrival frames' span is put in the history as its oldest pose, with the velocity's
  // covariance, until velocity_frames tracked poses replace it.
  bool seed_from_arrival = true;
  // The arrival measures no rotation: the seeded pose's rotation is the start pose's, uncertain
  // by the panel's rotation rate over the span, which a curve sets to its curvature times the
  // speed. This is the sharpest curvature of the line (SPEC: 54 cm of travel; the simulator's
  // curve_deg up to +-30 deg: 30 / 54 deg/cm), times the arrival's measured speed (door at 1.5
  // cm/s: 0.83 deg/s), taken as one standard deviation.
  double arrival_max_curvature_deg_per_cm = 30.0 / 54.0;
};

// Our addition: the image-space thresholds above were set on renders at the simulator's default
// sensor noise (sigma = 2 grey levels at grey 128, issue 5's figure). With `measure` on
// (supervised mode), the tracking controller measures the noise of its start frames
// (estimateNoiseSigma, noise_estimate.h, over the MFs' bounding box plus roi_margin_px in each
// view, the RMS of the two views) and, where it exceeds thresholds_sigma_grey, adapts what that
// noise sets (noise_scaled_options.h): (1) the reference match's ZNCC is corrected for the excess
// noise variance in both windows (the correlation of the underlying signals, Spearman's
// correction for attenuation), so min_zncc keeps its meaning: at sigma 6 a 25-grey corner's true
// match correlates at ~0.7 and every match was refused (door-all seed 21, noise.sigma 6: no
// reference correction after frame 9, a common pose drift to 10 px); (2) fine.image_drift_px and
// motion_prior.image_sigma_px, a good MF's model miss, grow with the noise: LK's and the match's
// errors scale with sigma over the corner's gradient, and so does the set-up cloud's error
// (taken on the same sensor). Not scaled, measured on that run: the LK residual gate (raised by
// the expected noise part, 2 sigma / sqrt(pi) per pixel, it lets LK tracks onto the robot arm
// through: 2D max 2.4 -> 2.7 px), the brightness-change test's noise (its fits at sigma 2 are
// accepted more readily, which door-all's lighting change needs: 2.4 -> 4.6 px) and the coarse
// tolerances (no effect). Never tightened below the sigma-2 values (which hold appearance change
// too, not only noise).
struct ImageNoiseOptions {
  bool measure = true;     // measure the start frames' noise and adapt the thresholds (supervised mode)
  int roi_margin_px = 24;  // around the MFs' bounding box: the panel, not the background
  // The measured noise up to which the thresholds hold as set: the renders they were measured on
  // read 1.96-2.19 grey (data-v3 seed 1 door-all, door-robot, door-people, fender-people: the
  // shot-noise part grows on panels brighter than grey 128), plus the estimate's spread. Above
  // it the tolerances scale by measured / thresholds_sigma_grey and the ZNCC removes
  // measured^2 - thresholds_sigma_grey^2 of noise variance.
  double thresholds_sigma_grey = 2.5;
};

struct TrackingOptions {
  // false = plain pyramidal LK with the residual gate only (`panelmark track --no-supervision`):
  // no coarse or fine supervision, no prediction, no Sampson correction of the tracked points.
  bool supervision = true;
  TrackingLkOptions lk;                    // frame-to-frame LK per view (4.4.1)
  CoarseSupervisionOptions coarse;         // coarse supervision (5.4.1)
  FineSupervisionOptions fine;             // fine supervision (5.4.2.2)
  VncOptions vnc;                          // VNC re-matching of drifted MFs (5.4.2.2)
  ReferenceRegistrationOptions reference;  // drift correction against the reference (our addition)
  MotionPriorOptions motion_prior;         // constant-velocity prior on the fine fit (our addition)
  ImageNoiseOptions noise;                 // thresholds adapted to the measured image noise (our addition)
  int sampson_iterations = 2;      // 5.4.2.1: Sampson's correction applied twice
  TriangulationMethod triangulation = TriangulationMethod::Linear;  // 5.2: linear (mid-point alt.)
  MotionMethod motion = MotionMethod::Arun;                         // 5.3: Arun (Kuang-Liu alt.)
};

}  // namespace pm
