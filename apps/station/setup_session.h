#pragma once
// The panel-type set-up controller that the command line (`panelmark setup`) and the GUI both
// call: a recording's init/ and background/ frames + the engineer's clicks -> the set-up
// (engine/tracking/setup_controller.h) and its re-initialization offset at the set-up pose
// (engine/tracking/start_noise_estimate.h) -> a new initialization folder in the station store ->
// the panel type recorded. A failed set-up leaves an existing panel type exactly as it was.

#include <optional>
#include <string>
#include <vector>

#include "engine/core/expected.h"
#include "engine/tracking/panel_type_config.h"
#include "engine/tracking/setup_controller.h"

namespace pm::station {

struct SetupSessionRequest {
  std::string store_dir;                    // created if missing
  std::string dataset_dir;
  std::string panel_type;                   // letters, digits, '_', '.', '-' (max 64)
  std::optional<std::vector<Vec2>> clicks;  // default: the dataset's init/mf_clicks.json
  PanelTypeConfig config;                   // every threshold of the panel type
  std::string user;                         // audit; empty = $USER
};

struct SetupSessionSummary {
  SetupReport report;
  long long panel_type_id = 0;
  std::string init_folder;                  // absolute path of the new initialization folder
  bool used_store_calibration = false;      // false: the dataset's calib/sspme.yml
};

bool isValidPanelTypeName(const std::string& name);

Expected<SetupSessionSummary> runSetupSession(const SetupSessionRequest& request);

}  // namespace pm::station
