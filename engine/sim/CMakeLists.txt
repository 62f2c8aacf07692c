target_sources(pm_engine PRIVATE
  board_renderer.cpp  # calibration sessions (issue 6)
  calibration_sessions.cpp
)
