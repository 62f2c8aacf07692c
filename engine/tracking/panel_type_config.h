#pragma once
// Every option struct of a panel type (set-up, detection, re-initialization, tracking), read and
// written as JSON so that a panel type's configuration can set any threshold (options_json.h:
// reading starts from the defaults and overrides only the keys given; an unknown key or a value
// of the wrong type is an error naming the key). Every key with its default:
// docs/panel-type-options.md.

#include <string>

#include "engine/core/expected.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct PanelTypeConfig {
  SetupOptions setup;
  DetectionOptions detection;
  ReinitializationOptions reinitialization;
  // TrackingOptions (tracking_options.h) as the JSON text given: only the keys the panel type
  // sets ("{}" = all defaults). Checked when read; each run parses it with
  // trackingOptionsFromJson (tracking_options_json.h), the keys not in it taking the built-in
  // defaults of that build.
  std::string tracking_json = "{}";
};

std::string panelTypeConfigToJson(const PanelTypeConfig& config, int indent = 2);
// `source` names the input in error messages (a file path, "--json", ...).
Expected<PanelTypeConfig> panelTypeConfigFromJson(const std::string& text,
                                                  const std::string& source = "panel type options");

}  // namespace pm
