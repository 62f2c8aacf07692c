target_sources(pm_engine PRIVATE
  default_rigs.cpp
)
