# Tracking controller, supervision, results and evaluation (the tracking side of issue 5).
panelmark_test(test_tracking
  SOURCES
    test_tracking_controller.cpp
    test_supervision.cpp
    test_track_result.cpp
  LIBS pm_engine
  LABELS engine)
# Set-up, object detection, re-initialization, detector comparison (the set-up side of issue 5).
panelmark_test(test_setup
  SOURCES
    test_setup.cpp
    test_setup_sim.cpp
  LIBS pm_engine pm_db
  LABELS engine)
