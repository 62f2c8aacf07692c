target_sources(pm_engine PRIVATE
  board_renderer.cpp  # calibration sessions (issue 6)
  calibration_sessions.cpp
  ray_scene.cpp
  shading.cpp
  view_renderer.cpp
  panel_model.cpp
  scenario.cpp
  station_layout.cpp
  station_simulator.cpp
)
