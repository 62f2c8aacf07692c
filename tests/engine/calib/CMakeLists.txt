panelmark_test(test_calib
  SOURCES
    test_stereo_real_data.cpp
    test_sim_sessions.cpp
    test_sls_link.cpp
    test_calib_errors.cpp
  LIBS pm_engine
  LABELS engine calib)
