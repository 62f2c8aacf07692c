target_sources(pm_engine PRIVATE
  calibration_sessions.cpp
)
