find_package(nlohmann_json 3.10 REQUIRED)

panelmark_test(test_cli
  SOURCES test_cli.cpp
  LIBS pm_engine
  LABELS cli)
add_dependencies(test_cli panelmark)

panelmark_test(test_track_cli
  SOURCES test_track_cli.cpp
  LIBS pm_engine nlohmann_json::nlohmann_json
  LABELS cli tracking)
add_dependencies(test_track_cli panelmark)

# The panel-type options reference (docs/panel-type-options.*) against the engine's defaults.
panelmark_test(test_options_reference
  SOURCES test_options_reference.cpp
  LIBS pm_engine nlohmann_json::nlohmann_json
  LABELS cli docs)
