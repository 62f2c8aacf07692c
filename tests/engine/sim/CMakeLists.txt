panelmark_test(test_sim
  SOURCES test_scenario.cpp test_station_simulator.cpp test_corner_rendering.cpp image_measures.cpp
  LIBS pm_engine
  LABELS engine sim)
