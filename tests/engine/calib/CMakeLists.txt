panelmark_test(test_calib
  SOURCES
    test_stereo_real_data.cpp
    test_sim_sessions.cpp
    test_sls_link.cpp
    test_calib_errors.cpp
  LIBS pm_engine
  LABELS engine calib)
if(TARGET pm_db)
  # The command line as a process, with the station store (the store hook of issue 6).
  panelmark_test(test_calibrate_cli
    SOURCES test_calibrate_cli.cpp
    LIBS pm_engine pm_db
    LABELS apps calib)
endif()
