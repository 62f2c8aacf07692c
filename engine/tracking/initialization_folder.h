#pragma once
// The initialization folder of a panel type (thesis 4.2.1, 4.2.4): frames, signature patches,
// MFs, 3D MFs, topology buffers and the panel type's options. Layout (docs/estimator.md):
//   initialization.json   MFs (image pixels), 3D MFs (CamR, m), patch rects, buffers, options,
//                         the re-initialization offset at the set-up pose (absent in older folders)
//   init_L.png init_R.png background_L.png background_R.png      8-bit grey
//   patches/MM_L.png patches/MM_R.png                            signature patches, 0/255
// Writing is atomic: everything goes to a temporary sibling folder which then replaces the
// target in one rename (an existing folder is swapped out and removed only afterwards), so a
// reader sees the old folder or the new one, never a mixture.

#include <string>

#include "engine/core/expected.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/panel_type_config.h"

namespace pm {

inline constexpr const char* kInitializationFile = "initialization.json";

Status writeInitializationFolder(const std::string& dir, const InitializationData& data,
                                 const PanelTypeConfig& config);

struct InitializationFolder {
  InitializationData data;
  PanelTypeConfig config;
};

// Errors name the file and the problem (missing, unreadable, wrong size, inconsistent counts, a
// corrupt key). A folder without the re-initialization offset reads with it empty.
Expected<InitializationFolder> readInitializationFolder(const std::string& dir);

}  // namespace pm
