# Tracking controller, supervision, results and evaluation (the tracking side of issue 5).
panelmark_test(test_tracking
  SOURCES
    test_tracking_controller.cpp
    test_supervision.cpp
    test_track_result.cpp
    test_options_json.cpp
  LIBS pm_engine
  LABELS engine)
# Set-up, object detection, re-initialization, detector comparison (the set-up side of issue 5).
panelmark_test(test_setup
  SOURCES
    test_setup.cpp
    test_setup_sim.cpp
  LIBS pm_engine pm_db
  LABELS engine)
# Rigid consensus of re-initialization matches with a prior motion (synthetic, no render).
panelmark_test(test_rigid_consensus
  SOURCES test_rigid_consensus.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Sub-pixel bias of MF refinement (cornerSubPix, edge intersection) on synthetic corners and the
# simulator's door and fender (renders its own noise-free and noisy datasets).
panelmark_test(test_mf_corner_bias
  SOURCES test_mf_corner_bias.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Set-up under defocus blur on a simulator render (door-clean, blur 2): every MF against the truth.
panelmark_test(test_setup_blur_sim
  SOURCES test_setup_blur_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Set-up under heavy sensor noise on simulator renders (door-clean, noise 6, seeds 21 and 24): MF depth.
panelmark_test(test_setup_noise_sim
  SOURCES test_setup_noise_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
# A repeated frame while tracking (door-all seed 12, the whole travel): kept, not tracked.
panelmark_test(test_repeated_frame_sim
  SOURCES test_repeated_frame_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
# A fender arriving turned 25 deg (door-rotated's trajectory): detection within one frame of its
# closest approach, the start-model fusion's start noise per panel type (own 11- and 1-frame renders).
panelmark_test(test_turned_fender_sim
  SOURCES test_turned_fender_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
# The same turned fender re-initialized at its detection frame: each MF refined as at set-up
# (hole centre, silhouette vertex), and the MF kinds in the initialization folder.
panelmark_test(test_turned_fender_reinit_sim
  SOURCES test_turned_fender_reinit_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Object detection on simulator arrivals: the criterion frame (door-clean) and the arrival rule
# for a turned, closer panel (door-rotated); renders its own 12-frame datasets.
panelmark_test(test_detection_sim
  SOURCES test_detection_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
# The arrival rule's direct ZNCC search against cv::matchTemplate, which it replaces.
panelmark_test(test_zncc_peak
  SOURCES test_zncc_peak.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Re-initialization's per-MF vote search: coarse to fine against the exhaustive search.
panelmark_test(test_mf_vote_search
  SOURCES test_mf_vote_search.cpp
  LIBS pm_engine
  LABELS engine tracking)
# The tracker through the simulator's lighting change (door-light, 9 frames, started from truth):
# the brightness-change check of LK against raw LK.
panelmark_test(test_tracking_light_sim
  SOURCES test_tracking_light_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Blurred-wedge corner model of MF refinement under defocus blur (synthetic wedges, no renders).
panelmark_test(test_corner_model_fit
  SOURCES test_corner_model_fit.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Detection's closest-approach prediction on synthetic arrivals at 0.5 to 30 Hz.
panelmark_test(test_arrival_trajectory
  SOURCES test_arrival_trajectory.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Set-up of round-hole and silhouette-corner MFs (the fender) against the truth; the door's set-up
# unchanged. Renders one frame of each.
panelmark_test(test_fender_setup
  SOURCES test_fender_setup.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Re-initialization on a frame whose pose the MFs seen by both views do not pin down: the
# pipeline's look-back to the previous frame (renders its own 11-frame door-clean and doctors it).
panelmark_test(test_reinit_lookback
  SOURCES test_reinit_lookback.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Drift correction against the reference appearance: synthetic corners, and a door-clean render
# tracked from a pose offset in depth and yaw (renders its own 11 frames).
panelmark_test(test_reference_registration
  SOURCES test_reference_registration.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Fusion of the re-initialized MFs' depth with the set-up's (setup_depth_fusion.h).
panelmark_test(test_setup_depth_fusion
  SOURCES test_setup_depth_fusion.cpp
  LIBS pm_engine
  LABELS engine tracking)
# The fine-supervision model fused from the set-up cloud and the start frame (start_model_fusion.h).
panelmark_test(test_start_model_fusion
  SOURCES test_start_model_fusion.cpp
  LIBS pm_engine
  LABELS engine tracking)
# The constant-velocity motion prior: its prediction, and its effect in the pose fit when few /
# all MFs are measured in both views; the arrival velocity seeding it after re-initialization
# (synthetic projections, no renders).
panelmark_test(test_motion_prior
  SOURCES test_motion_prior.cpp
  LIBS pm_engine
  LABELS engine tracking)

panelmark_test(test_noise_scaled_options
  SOURCES test_noise_scaled_options.cpp
  LIBS pm_engine
  LABELS engine tracking)

panelmark_test(test_setup_quality
  SOURCES test_setup_quality.cpp
  LIBS pm_engine
  LABELS engine tracking)
# A CamR corner refined around the coarse gate's prediction, re-measured where the stereo
# registration finds CamL's MF (synthetic noisy corner, no render).
panelmark_test(test_gate_prediction_remeasure
  SOURCES test_gate_prediction_remeasure.cpp
  LIBS pm_engine
  LABELS engine tracking)
# The tabulated normal CDF and density of the silhouette fit against std::erfc / std::exp.
panelmark_test(test_normal_table
  SOURCES test_normal_table.cpp
  LIBS pm_engine
  LABELS engine tracking)
# The coarse gate's stereo prediction at set-up (epipolar plane vs the thesis' translation), synthetic.
panelmark_test(test_stereo_gate_prediction
  SOURCES test_stereo_gate_prediction.cpp
  LIBS pm_engine
  LABELS engine tracking)
# Re-initialization under blur: the corner model from the set-up's measured blur (3 one-frame renders).
panelmark_test(test_reinit_blur_sim
  SOURCES test_reinit_blur_sim.cpp
  LIBS pm_engine
  LABELS engine tracking)
