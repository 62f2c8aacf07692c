#pragma once
// Moving a panel type between stations as ONE file: a SQLite archive (the `sqlar` table that
// `sqlite3 -A` understands, stored uncompressed) holding the initialization folder under
// "init/", plus a `panelmark_export` table with the panel type's record. See docs/store.md.

#include <string>

#include "db/store.h"
#include "engine/core/expected.h"

namespace pm::db {

struct ExportSummary {
  std::string panel_type;
  size_t files = 0;
  uint64_t bytes = 0;
};

// Writes `archive_path` (must not exist; written to a temporary name and renamed when done).
Expected<ExportSummary> exportPanelType(Store& store, const std::string& name,
                                        const std::string& archive_path);

struct ImportOptions {
  bool replace = false;  // overwrite an existing panel type of the same name
};

// All or nothing: the files land in a fresh "<store>/panel_types/<name>.<stamp>/" and the record
// is upserted to point at it in one transaction; on any failure (or a crash) the store's
// database and the previous folder are as they were. A replaced folder is removed afterwards
// only if an earlier import created it.
Expected<ExportSummary> importPanelType(Store& store, const std::string& archive_path,
                                        const ImportOptions& options = {});

}  // namespace pm::db
