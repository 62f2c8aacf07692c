#pragma once
// The result of one tracking run (`panelmark track --json FILE`), written and read as JSON
// (docs/formats.md, "Tracking result"). Names match DS/truth/frames.json: mf_left, mf_right,
// mf_3d (metres, CamR), motion (previous -> current frame, X_cur = R X_prev + T).

#include <optional>
#include <string>
#include <vector>

#include "engine/core/expected.h"
#include "engine/geometry/types.h"
#include "engine/tracking/events.h"

namespace pm {

inline constexpr const char* kStateWaiting = "waiting";    // no part detected yet
inline constexpr const char* kStateReinit = "reinit";      // detected, MFs re-initialized
inline constexpr const char* kStateTracking = "tracking";  // tracked from the previous frame
inline constexpr const char* kStateSkipped = "skipped";    // frame missing/unreadable/wrong size

struct TrackFrameResult {
  int index = 0;
  double t = 0.0;
  std::string state = kStateWaiting;
  std::vector<Vec2> mf_left, mf_right;  // image pixels, click order; NaN (null) = lost
  Points3 mf_3d;                        // CamR, metres; empty while waiting
  RigidTransform motion;                // previous -> current; identity when unknown
  bool motion_valid = false;
  RigidTransform pose;                  // first tracked (re-initialized) frame -> current
  std::vector<SupervisionEvent> events;
  std::string note;                     // why a frame was skipped, ...
};

struct TrackResult {
  std::string dataset;
  std::string panel_type;
  bool supervision = true;
  int mf_count = 0;
  std::optional<int> detected_frame;
  std::optional<long long> run_id;      // the run in the station store, when stored
  std::vector<TrackFrameResult> frames;
};

Status writeTrackResult(const TrackResult& result, const std::string& path);  // atomic
Expected<TrackResult> readTrackResult(const std::string& path);

}  // namespace pm
