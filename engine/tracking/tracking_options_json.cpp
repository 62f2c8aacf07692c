#include "engine/tracking/tracking_options_json.h"

#include <functional>
#include <map>

#include <nlohmann/json.hpp>

namespace pm {
namespace {

using nlohmann::json;

// One table of (key, reader, writer) per struct keeps reading and writing in step.
template <class S>
struct Fields {
  std::map<std::string, std::function<Status(S&, const json&, const std::string&)>> read;
  std::map<std::string, std::function<json(const S&)>> write;

  template <class T>
  Fields& add(const std::string& key, T S::*member) {
    read[key] = [member](S& s, const json& j, const std::string& where) -> Status {
      if constexpr (std::is_same_v<T, bool>) {
        if (!j.is_boolean()) return makeError(where + ": expected true or false");
      } else if constexpr (std::is_integral_v<T>) {
        if (!j.is_number_integer()) return makeError(where + ": expected an integer");
      } else {
        if (!j.is_number()) return makeError(where + ": expected a number");
      }
      s.*member = j.get<T>();
      return {};
    };
    write[key] = [member](const S& s) { return json(s.*member); };
    return *this;
  }

  Status apply(S& s, const json& j, const std::string& where) const {
    if (!j.is_object()) return makeError(where + ": expected an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      auto f = read.find(it.key());
      if (f == read.end()) return makeError(where + "." + it.key() + ": unknown key");
      if (auto st = f->second(s, it.value(), where + "." + it.key()); !st) return st;
    }
    return {};
  }
  json dump(const S& s) const {
    json j = json::object();
    for (const auto& [k, w] : write) j[k] = w(s);
    return j;
  }
};

Fields<TrackingLkOptions> lkFields() {
  Fields<TrackingLkOptions> f;
  f.add("pyramid_levels", &TrackingLkOptions::pyramid_levels)
      .add("window_px", &TrackingLkOptions::window_px)
      .add("residual_gate", &TrackingLkOptions::residual_gate)
      .add("max_iterations", &TrackingLkOptions::max_iterations)
      .add("epsilon_px", &TrackingLkOptions::epsilon_px)
      .add("predict_from_previous_motion", &TrackingLkOptions::predict_from_previous_motion)
      .add("brightness_change", &TrackingLkOptions::brightness_change)
      .add("noise_sigma_grey", &TrackingLkOptions::noise_sigma_grey)
      .add("brightness_change_chi2", &TrackingLkOptions::brightness_change_chi2)
      .add("brightness_change_max_shift_px", &TrackingLkOptions::brightness_change_max_shift_px)
      .add("normalize_window_px", &TrackingLkOptions::normalize_window_px)
      .add("normalize_floor_grey", &TrackingLkOptions::normalize_floor_grey)
      .add("normalize_scale", &TrackingLkOptions::normalize_scale);
  return f;
}
Fields<CoarseSupervisionOptions> coarseFields() {
  Fields<CoarseSupervisionOptions> f;
  f.add("distance_tolerance_px", &CoarseSupervisionOptions::distance_tolerance_px)
      .add("displacement_tolerance_px", &CoarseSupervisionOptions::displacement_tolerance_px)
      .add("flow_tolerance_px", &CoarseSupervisionOptions::flow_tolerance_px)
      .add("cross_view_extrapolation", &CoarseSupervisionOptions::cross_view_extrapolation)
      .add("previous_motion_fallback", &CoarseSupervisionOptions::previous_motion_fallback)
      .add("most_support", &CoarseSupervisionOptions::most_support);
  return f;
}
Fields<FineSupervisionOptions> fineFields() {
  Fields<FineSupervisionOptions> f;
  f.add("drift_threshold", &FineSupervisionOptions::drift_threshold)
      .add("min_good_mfs", &FineSupervisionOptions::min_good_mfs)
      .add("min_distance_factor", &FineSupervisionOptions::min_distance_factor)
      .add("min_area_factor", &FineSupervisionOptions::min_area_factor)
      .add("retries", &FineSupervisionOptions::retries)
      .add("reproject_all", &FineSupervisionOptions::reproject_all)
      .add("image_space_fit", &FineSupervisionOptions::image_space_fit)
      .add("image_drift_px", &FineSupervisionOptions::image_drift_px)
      .add("fit_measured_only", &FineSupervisionOptions::fit_measured_only)
      .add("fit_one_view_mfs", &FineSupervisionOptions::fit_one_view_mfs)
      .add("setup_reference", &FineSupervisionOptions::setup_reference)
      .add("consensus_fit", &FineSupervisionOptions::consensus_fit);
  return f;
}
Fields<VncOptions> vncFields() {
  Fields<VncOptions> f;
  f.add("mask_window_px", &VncOptions::mask_window_px)
      .add("search_px", &VncOptions::search_px)
      .add("min_score", &VncOptions::min_score);
  return f;
}
Fields<ReferenceRegistrationOptions> referenceFields() {
  Fields<ReferenceRegistrationOptions> f;
  f.add("enabled", &ReferenceRegistrationOptions::enabled)
      .add("window_px", &ReferenceRegistrationOptions::window_px)
      .add("max_iterations", &ReferenceRegistrationOptions::max_iterations)
      .add("epsilon_px", &ReferenceRegistrationOptions::epsilon_px)
      .add("min_zncc", &ReferenceRegistrationOptions::min_zncc)
      .add("max_shift_px", &ReferenceRegistrationOptions::max_shift_px)
      .add("event_min_shift_px", &ReferenceRegistrationOptions::event_min_shift_px)
      .add("lk_step_sigma_px", &ReferenceRegistrationOptions::lk_step_sigma_px)
      .add("match_sigma_px", &ReferenceRegistrationOptions::match_sigma_px)
      .add("one_view_matches", &ReferenceRegistrationOptions::one_view_matches);
  return f;
}

}  // namespace

std::string trackingOptionsToJson(const TrackingOptions& o, int indent) {
  json j = {{"supervision", o.supervision},
            {"lk", lkFields().dump(o.lk)},
            {"coarse", coarseFields().dump(o.coarse)},
            {"fine", fineFields().dump(o.fine)},
            {"vnc", vncFields().dump(o.vnc)},
            {"reference", referenceFields().dump(o.reference)},
            {"sampson_iterations", o.sampson_iterations},
            {"triangulation", o.triangulation == TriangulationMethod::Linear ? "linear" : "mid-point"},
            {"motion", o.motion == MotionMethod::Arun ? "arun" : "kuang-liu"}};
  return j.dump(indent);
}

Expected<TrackingOptions> trackingOptionsFromJson(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    return makeError(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) return makeError(source + ": expected an object");
  TrackingOptions o;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string k = it.key(), where = source + ": " + k;
    const json& v = it.value();
    Status st;
    if (k == "supervision") {
      if (!v.is_boolean()) return makeError(where + ": expected true or false");
      o.supervision = v.get<bool>();
    } else if (k == "lk") st = lkFields().apply(o.lk, v, where);
    else if (k == "coarse") st = coarseFields().apply(o.coarse, v, where);
    else if (k == "fine") st = fineFields().apply(o.fine, v, where);
    else if (k == "vnc") st = vncFields().apply(o.vnc, v, where);
    else if (k == "reference") st = referenceFields().apply(o.reference, v, where);
    else if (k == "sampson_iterations") {
      if (!v.is_number_integer()) return makeError(where + ": expected an integer");
      o.sampson_iterations = v.get<int>();
    } else if (k == "triangulation") {
      const std::string s = v.is_string() ? v.get<std::string>() : "";
      if (s == "linear") o.triangulation = TriangulationMethod::Linear;
      else if (s == "mid-point") o.triangulation = TriangulationMethod::MidPoint;
      else return makeError(where + ": expected \"linear\" or \"mid-point\"");
    } else if (k == "motion") {
      const std::string s = v.is_string() ? v.get<std::string>() : "";
      if (s == "arun") o.motion = MotionMethod::Arun;
      else if (s == "kuang-liu") o.motion = MotionMethod::KuangLiu;
      else return makeError(where + ": expected \"arun\" or \"kuang-liu\"");
    } else {
      return makeError(where + ": unknown key");
    }
    if (!st) return st.error();
  }
  if (o.lk.pyramid_levels < 1 || o.lk.window_px < 3 || o.vnc.search_px < 1 || o.vnc.mask_window_px < 3 ||
      o.reference.window_px < 3)
    return makeError(source + ": lk.pyramid_levels >= 1, lk.window_px >= 3, vnc sizes >= 1/3, "
                     "reference.window_px >= 3 required");
  return o;
}

}  // namespace pm
