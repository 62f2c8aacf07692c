#include "engine/tracking/tracking_options_json.h"

#include <nlohmann/json.hpp>

#include "engine/tracking/options_json.h"

namespace pm {

// The enums by name (the names of docs/panel-type-options.md).
void to_json(nlohmann::json& j, const TriangulationMethod& m) {
  j = m == TriangulationMethod::Linear ? "linear" : "mid-point";
}
void from_json(const nlohmann::json& j, TriangulationMethod& m) {
  const auto s = j.get<std::string>();
  if (s == "linear") m = TriangulationMethod::Linear;
  else if (s == "mid-point") m = TriangulationMethod::MidPoint;
  else throw nlohmann::json::other_error::create(501, "triangulation must be \"linear\" or \"mid-point\", not \"" + s + "\"", &j);
}
void to_json(nlohmann::json& j, const MotionMethod& m) { j = m == MotionMethod::Arun ? "arun" : "kuang-liu"; }
void from_json(const nlohmann::json& j, MotionMethod& m) {
  const auto s = j.get<std::string>();
  if (s == "arun") m = MotionMethod::Arun;
  else if (s == "kuang-liu") m = MotionMethod::KuangLiu;
  else throw nlohmann::json::other_error::create(501, "motion must be \"arun\" or \"kuang-liu\", not \"" + s + "\"", &j);
}

// Every field of tracking_options.h, by its name (options_json.h).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TrackingLkOptions, pyramid_levels, window_px, residual_gate,
                                                max_iterations, epsilon_px, predict_from_previous_motion,
                                                brightness_change, noise_sigma_grey, brightness_change_chi2,
                                                brightness_change_max_shift_px, normalize_window_px,
                                                normalize_floor_grey, normalize_scale)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CoarseSupervisionOptions, distance_tolerance_px,
                                                displacement_tolerance_px, flow_tolerance_px,
                                                cross_view_extrapolation, previous_motion_fallback, most_support)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FineSupervisionOptions, drift_threshold, min_good_mfs,
                                                min_distance_factor, min_area_factor, retries, reproject_all,
                                                fit_measured_only, image_space_fit, image_drift_px, setup_reference,
                                                consensus_fit, start_fusion, start_fusion_passes,
                                                start_fusion_setup_view_sigma_px,
                                                start_fusion_setup_disparity_sigma_px,
                                                start_fusion_start_view_sigma_px,
                                                start_fusion_start_disparity_sigma_px, start_fusion_chi2,
                                                start_fusion_noise_from_setup,
                                                fit_one_view_mfs)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VncOptions, mask_window_px, search_px, min_score)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ReferenceRegistrationOptions, enabled, window_px, max_iterations,
                                                epsilon_px, min_zncc, max_shift_px, event_min_shift_px,
                                                lk_step_sigma_px, match_sigma_px, start_appearance,
                                                one_view_matches, gain_noise_correction)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MotionPriorOptions, enabled, velocity_frames, image_sigma_px,
                                                along_sigma_mm_per_s, across_sigma_mm_per_s,
                                                rotation_sigma_deg_per_s, seed_from_arrival,
                                                arrival_max_curvature_deg_per_cm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ImageNoiseOptions, measure, roi_margin_px, thresholds_sigma_grey)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TrackingOptions, supervision, lk, coarse, fine, vnc, reference,
                                                motion_prior, noise, sampson_iterations, triangulation, motion)

std::string trackingOptionsToJson(const TrackingOptions& o, int indent) {
  return nlohmann::json(o).dump(indent);
}

Expected<TrackingOptions> trackingOptionsFromJson(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return makeError(source + ": not valid JSON (" + e.what() + ")");
  }
  auto o = readOptionsJson(j, TrackingOptions{}, source, "");
  if (!o) return o;
  if (o->lk.pyramid_levels < 1 || o->lk.window_px < 3 || o->vnc.search_px < 1 || o->vnc.mask_window_px < 3 ||
      o->reference.window_px < 3)
    return makeError(source + ": lk.pyramid_levels >= 1, lk.window_px >= 3, vnc sizes >= 1/3, "
                     "reference.window_px >= 3 required");
  if (o->noise.roi_margin_px < 0) return makeError(source + ": noise.roi_margin_px must be >= 0");
  return o;
}

}  // namespace pm
