# The station store (SQLite, no Qt, no OpenCV). See issue "Station store" and docs/store.md.
# Only engine/core/expected.h (header-only) is used from the engine, so pm_db does not link
# pm_engine and pulls in neither OpenCV nor Eigen.
find_package(nlohmann_json 3.10 REQUIRED)
panelmark_library(pm_db
  SOURCES sqlite.cpp migrations.cpp store.cpp run_recorder.cpp panel_type_archive.cpp
  PUBLIC_LIBS SQLite::SQLite3 Threads::Threads
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
