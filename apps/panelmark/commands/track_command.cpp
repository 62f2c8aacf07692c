// panelmark track: detection -> re-initialization -> tracking over a dataset's frames, stored as
// a run in the station store. The work is the station's track controller
// (apps/station/track_session.h), the same one the GUI runs.

#include <fstream>
#include <iostream>

#include "apps/panelmark/commands/commands.h"
#include "apps/station/track_session.h"

namespace pm::cli {
namespace {

int runTrack(const Args& a) {
  station::TrackSessionRequest req;
  req.store_dir = a.get("store");
  req.panel_type = a.get("panel-type");
  req.dataset_dir = a.get("dataset");
  req.supervision = !a.has("no-supervision");
  if (a.has("tracking-options")) {
    const std::string file = a.get("tracking-options");
    std::ifstream in(file);
    if (!in) return fail("cannot read tracking options file '" + file + "'");
    req.tracking_options_json.assign(std::istreambuf_iterator<char>(in), {});
    req.tracking_options_source = file;
  }
  if (a.has("start-frame")) {
    auto n = a.integer("start-frame");
    if (!n || *n < 0) return usageError("panelmark track", "--start-frame must be a frame index >= 0");
    req.start_frame = static_cast<int>(*n);
  }
  auto summary = station::runTrackSession(req);
  if (!summary) return fail(summary.message());
  const TrackResult& result = summary->result;
  int tracked = 0, events = 0;
  for (const auto& f : result.frames) {
    tracked += f.state == kStateTracking;
    events += static_cast<int>(f.events.size());
  }
  if (a.has("json"))
    if (auto s = writeTrackResult(result, a.get("json")); !s) return fail(s.message());
  std::cout << "run " << summary->run_id << ": " << result.frames.size() << " frames, detected at "
            << (result.detected_frame ? std::to_string(*result.detected_frame) : "none") << ", "
            << tracked << " tracked, " << summary->frames_skipped << " skipped, " << events
            << " events" << (result.supervision ? "" : " (no supervision)") << "\n";
  for (const auto& f : result.frames)
    if (f.state == kStateSkipped) std::cerr << "frame " << f.index << " skipped: " << f.note << "\n";
  return kExitOk;
}

}  // namespace

Command makeTrackCommand() {
  return Command{
      .name = "track",
      .summary = "Detect, re-initialize and track a panel over a dataset; store the run.",
      .options = {{"store", "DIR", "station store folder", false, true},
                  {"panel-type", "NAME", "panel type set up in the store", false, true},
                  {"dataset", "DIR", "dataset folder (frames/, calib/)", false, true},
                  {"no-supervision", "", "plain pyramidal LK (no coarse/fine supervision)"},
                  {"tracking-options", "FILE", "tracking options JSON used instead of the panel type's; keys not in it take the built-in defaults"},
                  {"start-frame", "N", "diagnostic: skip detection, re-initialize at frame N"},
                  {"json", "FILE", "write the tracking result (docs/formats.md)"}},
      .details = "Tracking uses the store's active stereo calibration when there is one (its image\n"
                 "size must match the dataset), else the dataset's calib/sspme.yml.\n"
                 "Frames that are missing, unreadable or of the wrong size are logged and skipped;\n"
                 "every processed frame is committed to the store as the run goes.",
      .run = runTrack};
}

}  // namespace pm::cli
