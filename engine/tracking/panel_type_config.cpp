#include "engine/tracking/panel_type_config.h"

#include <nlohmann/json.hpp>

#include "engine/tracking/options_json.h"
#include "engine/tracking/tracking_options_json.h"

namespace pm {

void to_json(nlohmann::json& j, const View& v) { j = viewName(v); }
void from_json(const nlohmann::json& j, View& v) {
  const auto s = j.get<std::string>();
  if (s == "left") v = View::Left;
  else if (s == "right") v = View::Right;
  else throw nlohmann::json::other_error::create(501, "view must be \"left\" or \"right\", not \"" + s + "\"", &j);
}

// Every field of setup_options.h and the headers it includes, by its name (options_json.h).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CornerEdgeOptions, enabled, outer_radius_px, inner_radius_px,
                                                separation_px, step_model, strip_half_px, min_gradient,
                                                min_gradient_ratio, inlier_px, orientation_tol_deg, min_edgels,
                                                min_span_px, max_line_offset_px, min_angle_deg, max_shift_px,
                                                max_through_fraction, arm_length_px, arm_min_gradient_ratio,
                                                arm_max_gap_px, iterations)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CornerModelOptions, enabled, min_sigma_px, radius_px, max_radius_px,
                                                ring_radius_px, bisector_start_px, max_iterations, converge_px,
                                                max_residual_ratio, min_noise_grey, min_contrast_ratio,
                                                min_opening_deg, max_opening_deg, max_sigma_px, max_shift_px,
                                                retry_from_window_centre_px, junction, junction_min_cost_drop,
                                                junction_min_sector_deg, bevel, bevel_min_inner_px,
                                                unpaired_max_shift_px, pair_max_move_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(HoleCentreOptions, enabled, min_radius_px, max_radius_px,
                                                log_sigma_min_px, log_sigma_max_px, log_scales, min_blur_px,
                                                max_blur_px, margin_blur_widths, max_iterations,
                                                noise_sigma_grey, min_contrast_sigma, max_residual_sigma,
                                                max_centre_std_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MfRefinementOptions, quality_level, min_distance_px,
                                                roi_reserve_px, window_px, min_window_response_ratio, block_size, max_corners,
                                                subpix_half_window, subpix_max_iterations, subpix_epsilon,
                                                corner_model, edge_intersection, hole_centre)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(StereoCornerOptions, enabled, edges, lk_window_px,
                                                lk_max_iterations, lk_epsilon, max_disagreement_px,
                                                corner_disparity_weight, noise_reference_sigma_grey,
                                                noise_roi_margin_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GatePredictionRemeasureOptions, enabled, min_disagreement_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(StereoGatePredictionOptions, epipolar_plane, min_plane_spread_ratio,
                                                anchor_epipolar_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LkOptions, pyramid_levels, window_px, residual_max,
                                                max_iterations, epsilon)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CoarseGateOptions, distance_tol_px, relative_tol_px,
                                                flow_tol_px, accept_radius_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SignaturePatchOptions, patch_px, bdiff_ratio,
                                                max_over_mf_roi, min_threshold_grey)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SilhouetteCornerOptions, enabled, arm_px, seed_step_px,
                                                seed_directions, min_blur_px, max_blur_px, max_iterations,
                                                min_angle_deg, min_contrast_sigma, max_residual_sigma,
                                                max_vertex_std_px, max_vertex_std_click_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SilhouetteEdgeRunOptions, enabled, segment_px, min_segments,
                                                max_run_px, band_px, straight_sigma, seed_direction_std_deg,
                                                max_iterations)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SetupQualityOptions, noise_warning_sigma_grey, window_px,
                                                weak_depth_sigma_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SetupOptions, refinement, stereo_lk, gate, patch,
                                                sampson_iterations, stereo_corner, stereo_restore_epipolar_px,
                                                gate_prediction_remeasure, stereo_gate_prediction, silhouette, silhouette_run,
                                                quality)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ArrivalTrajectoryOptions, consensus_inlier_px,
                                                consensus_max_scale, consensus_min_mfs, rigid_consensus,
                                                consensus_seed_px, rigid_max_rotation_deg,
                                                rigid_max_depth_shift_m, per_mf_deformation, min_sigma_px, outlier_sigmas,
                                                min_velocity_sigmas, max_sigma_periods, passed_sigmas,
                                                max_frames)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DetectionOptions, patch, similarity_min,
                                                arrival_camera, required_mfs,
                                                localization_tolerance_px, max_similarity_threshold,
                                                arrival_rule, arrival_search_px, arrival_min_zncc,
                                                arrival_reference_noise_grey,
                                                arrival_min_matched_fraction, trajectory)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ReinitializationOptions, registration_lk,
                                                coarse_alignment, alignment_inlier_px,
                                                alignment_min_inliers, alignment_iterations,
                                                alignment_max_update_px, alignment_margin_px, coarse_search, search_resolution,
                                                search_radius_px, search_scale_min, search_scale_max,
                                                search_scale_steps, search_foreshortening_min,
                                                search_foreshortening_steps, search_margin_px,
                                                vote_search, vote_patch_px, vote_coarse_stride,
                                                vote_fine_candidates,
                                                ecc_refinement, ecc_resolution, ecc_full_resolution,
                                                ecc_iterations, ecc_epsilon, refine_lk, local_search,
                                                local_patch_px, local_radius_px, local_min_zncc,
                                                local_ambiguity_zncc, local_min_contrast_grey,
                                                local_epipolar_band, local_epipolar_band_px,
                                                local_gate, gate, rigid_consensus,
                                                consensus_inlier_px, consensus_min_inliers,
                                                consensus_search_radius_px, consensus_search_rounds,
                                                consensus_robust_px,
                                                consensus_final_inlier_px,
                                                refinement_max_shift_px, match_sigma_px,
                                                max_stereo_pose_sigma_px, previous_frame_fallback,
                                                previous_frame_agreement_px, start_fit_measured_only,
                                                stereo_lk, refinement, corner_model_when_blurred,
                                                corner_model_min_setup_blur_px, sampson_iterations, stereo_corner,
                                                refine_by_setup_kind, hole_centre, silhouette, unrefined_silhouette_from_motion,
                                                setup_depth_fusion, fusion_setup_sigma_px,
                                                fusion_reinit_sigma_px)

namespace {

nlohmann::json toJson(const PanelTypeConfig& c) {
  nlohmann::json tracking = nlohmann::json::parse(c.tracking_json, nullptr, false);
  if (tracking.is_discarded()) tracking = nlohmann::json::object();
  return {{"setup", c.setup}, {"detection", c.detection},
          {"reinitialization", c.reinitialization}, {"tracking", tracking}};
}

template <class T>
Status readSection(const nlohmann::json& j, const char* section, const std::string& source, T& out) {
  if (!j.contains(section)) return {};
  auto r = readOptionsJson(j[section], out, source, section);
  if (!r) return r.error();
  out = std::move(*r);
  return {};
}

}  // namespace

std::string panelTypeConfigToJson(const PanelTypeConfig& config, int indent) {
  return toJson(config).dump(indent);
}

Expected<PanelTypeConfig> panelTypeConfigFromJson(const std::string& text, const std::string& source) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return makeError(source + ": not valid JSON");
  if (!j.is_object()) return makeError(source + ": expected a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "setup" && it.key() != "detection" && it.key() != "reinitialization" && it.key() != "tracking")
      return makeError(source + ": " + it.key() + ": unknown key");
  PanelTypeConfig c;
  if (auto s = readSection(j, "setup", source, c.setup); !s) return s.error();
  if (auto s = readSection(j, "detection", source, c.detection); !s) return s.error();
  if (auto s = readSection(j, "reinitialization", source, c.reinitialization); !s) return s.error();
  if (j.contains("tracking")) {
    if (!j["tracking"].is_object()) return makeError(source + ": tracking: expected an object");
    c.tracking_json = j["tracking"].dump();
    // Checked now, so that a wrong tracking key fails the set-up, not the first run.
    if (auto t = trackingOptionsFromJson(c.tracking_json, source + ": tracking"); !t) return makeError(t.message());
  }
  return c;
}

}  // namespace pm
