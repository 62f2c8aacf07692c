#pragma once
// Every option struct of a panel type (set-up, detection, re-initialization, tracking), read and
// written as JSON so that a panel type's configuration can set any threshold. Reading starts
// from the defaults and overrides only the keys given; an unknown key or a value of the wrong
// type is an error naming the key.

#include <string>

#include "engine/core/expected.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct PanelTypeConfig {
  SetupOptions setup;
  DetectionOptions detection;
  ReinitializationOptions reinitialization;
  // TrackingOptions (engine/tracking/tracking_options.h, the tracking engineer's) as JSON text;
  // kept verbatim here until that header exists and is wired into this struct.
  std::string tracking_json = "{}";
};

std::string panelTypeConfigToJson(const PanelTypeConfig& config, int indent = 2);
// `source` names the input in error messages (a file path, "--json", ...).
Expected<PanelTypeConfig> panelTypeConfigFromJson(const std::string& text,
                                                  const std::string& source = "panel type options");

}  // namespace pm
