#pragma once
// Plain records of the station store, one struct per table. Ids are SQLite rowids (0 = not yet
// stored). Times are ISO-8601 UTC text ("2026-12-12T10:30:00.123Z"); an empty time on insert is
// filled with "now". Relative file paths are relative to the store folder.
// Arrays are float64; their layout (what docs/store.md calls "xy pairs", "xyz triples" and
// "pose12") is stated at each field. A missing MF coordinate is NaN.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pm::db {

// Row-major R (9 values) followed by T (3 values): x' = R x + T.
using Pose12 = std::array<double, 12>;
inline constexpr Pose12 kIdentityPose12 = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};

struct StationRecord {
  int64_t id = 0;
  std::string name;
  std::string description;
  std::string created_at;
};

// Calibration kinds used by the station (free text so that later issues can add kinds).
inline constexpr const char* kCalibStereo = "stereo";      // SSPME rig file (rig_file.h YAML)
inline constexpr const char* kCalibHandEye = "hand_eye";   // CamR -> robot base
inline constexpr const char* kCalibSls = "sls";            // SLS frame -> CamR

struct CalibrationRecord {
  int64_t id = 0;
  int64_t station_id = 0;     // 0 on insert = the store's first station
  std::string kind;           // kCalibStereo, ...
  std::string file;           // calibration file (relative to the store or absolute)
  std::string metrics_json = "{}";  // e.g. {"rms_px":0.21,"views":14}
  bool active = false;        // at most one active calibration per kind
  std::string created_by;     // empty on insert = the store's user
  std::string created_at;
};

struct PanelTypeRecord {
  int64_t id = 0;
  std::string name;           // unique
  std::string init_folder;    // initialization folder (relative to the store or absolute)
  int mf_count = 0;           // number of model features, constant for the panel type
  std::string options_json = "{}";  // tracking options chosen at set-up
  std::string created_at;
  std::string updated_at;
};

inline constexpr const char* kRunRunning = "running";
inline constexpr const char* kRunCompleted = "completed";
inline constexpr const char* kRunFailed = "failed";
inline constexpr const char* kRunAborted = "aborted";

struct RunRecord {
  int64_t id = 0;
  int64_t panel_type_id = 0;
  std::vector<int64_t> calibration_ids;  // calibrations used by the run (any kinds)
  std::string source_dataset;            // dataset folder or "live"
  std::string started_at;
  std::string ended_at;                  // empty while running
  std::string status = kRunRunning;
  std::string summary_json = "{}";       // e.g. {"frames":300,"rmse_mm":1.2}
};

struct FrameRecord {
  int64_t run_id = 0;
  int64_t index = 0;               // frame index in the run, unique per run
  double t = 0.0;                  // seconds since the run's first frame
  std::string state;               // estimator state, e.g. "tracking", "reinit", "lost"
  std::vector<double> mf_left;     // xy pairs, pixel coordinates in CamL, MF order
  std::vector<double> mf_right;    // xy pairs, CamR
  std::vector<double> mf_3d;       // xyz triples, metres in CamR (the world frame)
  Pose12 motion = kIdentityPose12; // previous frame -> this frame
  Pose12 pose = kIdentityPose12;   // initialization pose -> this frame (cumulative)
};

struct EventRecord {
  int64_t id = 0;
  int64_t run_id = 0;
  std::optional<int64_t> frame_index;  // empty for run-level events
  std::string kind;                // e.g. "coarse_correction", "replenish", "detection", "error"
  std::string view;                // "L", "R", "3D" or empty
  std::optional<int64_t> mf;       // MF index concerned, if any
  std::string detail;              // free text or JSON for humans
};

struct DefectRecord {
  int64_t id = 0;
  int64_t run_id = 0;
  std::string label;                   // the SLS's defect id
  std::vector<double> points;          // xyz triples, robot base frame, metres
  std::array<double, 3> contact = {0, 0, 0};  // contact point (nearest the camera)
  std::array<double, 3> normal = {0, 0, 1};   // unit surface normal at the contact point
  std::vector<int32_t> triangles;      // Delaunay mesh: index triples into points
};

struct MarkRecord {
  int64_t id = 0;
  int64_t run_id = 0;
  std::optional<int64_t> defect_id;
  double t = 0.0;                      // seconds since the run's first frame
  std::array<double, 3> target = {0, 0, 0};  // intended mark position, robot base, metres
  Pose12 tcp_pose = kIdentityPose12;   // tool centre point pose commanded, robot base
  std::optional<double> error_m;       // distance to the ground-truth defect, when known
};

struct AuditEntry {
  int64_t id = 0;
  std::string at;
  std::string who;
  std::string action;   // e.g. "calibration.activate", "panel_type.upsert"
  std::string object;   // e.g. "calibration 4", "panel_type door-left"
  std::string detail;   // JSON: what changed
};

}  // namespace pm::db
