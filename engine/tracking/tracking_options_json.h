#pragma once
// TrackingOptions as JSON (a panel type's "tracking" options, PanelTypeConfig::tracking_json),
// by the same mechanism as the other blocks (options_json.h). Reading starts from the defaults
// and overrides only the keys given; an unknown key or a value of the wrong type is an error
// naming the key, and so are window sizes the tracker cannot use. Keys are the field names,
// nested by struct:
//   {"supervision": true, "lk": {"residual_gate": 350}, "coarse": {...}, "fine": {...},
//    "vnc": {...}, "sampson_iterations": 2, "triangulation": "linear", "motion": "arun"}

#include <string>

#include "engine/core/expected.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

std::string trackingOptionsToJson(const TrackingOptions& options, int indent = 2);
Expected<TrackingOptions> trackingOptionsFromJson(const std::string& text,
                                                  const std::string& source = "tracking options");

}  // namespace pm
