#pragma once
// The track controller that the command line (`panelmark track`) and the GUI both call:
// panel type from the station store -> initialization folder -> dataset -> detection,
// re-initialization and tracking (engine/tracking/track_pipeline.h) -> the run recorded in the
// store frame by frame (db/run_recorder.h), so a crash or a stop keeps every committed frame.

#include <functional>
#include <optional>
#include <string>

#include "engine/core/expected.h"
#include "engine/tracking/track_pipeline.h"
#include "engine/tracking/track_result.h"

namespace pm::station {

struct TrackSessionRequest {
  std::string store_dir;
  std::string panel_type;
  std::string dataset_dir;
  bool supervision = true;   // false = plain pyramidal LK (`--no-supervision`)
  std::string user;          // who started the run (audit); empty = $USER
  // Tracking options JSON replacing the panel type's (`--tracking-options`); empty = the panel
  // type's. `source` names it in errors.
  std::string tracking_options_json;
  std::string tracking_options_source;
  // Diagnostic: skip detection and re-initialize at this frame (`--start-frame`).
  std::optional<int> start_frame;
};

// Called after every frame (on the calling thread) with the frame pair it was tracked on (empty
// for a skipped frame). Return false to stop the run: it is then stored with status "stopped"
// and everything processed so far is kept.
using TrackObserver =
    std::function<bool(const TrackFrameResult& frame, const FramePair& images, int frame_count)>;

struct TrackSessionSummary {
  TrackResult result;
  long long run_id = 0;
  std::string status;        // "completed", or "aborted" when the observer stopped it
  int frames_processed = 0;
  int frames_skipped = 0;
};

Expected<TrackSessionSummary> runTrackSession(const TrackSessionRequest& request,
                                              const TrackObserver& observer = {});

}  // namespace pm::station
