panelmark_test(test_calib
  SOURCES
    test_stereo_real_data.cpp
  LIBS pm_engine
  LABELS engine calib)
