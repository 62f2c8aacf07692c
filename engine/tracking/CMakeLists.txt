# Estimator: set-up, detection, re-initialization (setup side) and tracking.
target_sources(pm_engine PRIVATE
  # set-up, detection, re-initialization
  mf_refinement.cpp
  corner_edge_refinement.cpp
  stereo_corner_refinement.cpp
  gate_prediction_remeasure.cpp
  setup_depth_fusion.cpp
  start_model_fusion.cpp
  start_noise_estimate.cpp
  corner_model_fit.cpp
  stereo_corner_model_pairing.cpp
  hole_centre_refinement.cpp
  noise_estimate.cpp
  noise_scaled_options.cpp
  setup_quality.cpp
  normal_table.cpp
  silhouette_corner_refinement.cpp
  silhouette_edge_run.cpp
  silhouette_rematch.cpp
  topology_buffers.cpp
  motion_prior.cpp
  arrival_velocity.cpp
  lk_registration.cpp
  coarse_gate.cpp
  signature_patch.cpp
  stereo_initialization.cpp
  setup_controller.cpp
  object_detector.cpp
  arrival_trajectory.cpp
  mf_pattern_pose.cpp
  zncc_peak.cpp
  mf_kind_refinement.cpp
  reinitialization_controller.cpp
  mf_local_search.cpp
  mf_vote_search.cpp
  rigid_consensus.cpp
  options_json.cpp
  panel_type_config.cpp
  initialization_folder.cpp
  detector_comparison.cpp
)
# tracking, results, evaluation
target_sources(pm_engine PRIVATE
  lk_brightness_change.cpp
  lk_tracker.cpp
  coarse_supervisor.cpp
  stereo_measurement.cpp
  vnc_matcher.cpp
  fine_supervisor.cpp
  reference_registration.cpp
  motion_estimator.cpp
  tracking_controller.cpp
  track_result.cpp
  evaluation.cpp
  track_pipeline.cpp
  tracking_options_json.cpp
)
