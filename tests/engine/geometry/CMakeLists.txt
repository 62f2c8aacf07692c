panelmark_test(test_geometry
  SOURCES
    test_camera.cpp
    test_epipolar.cpp
    test_triangulation.cpp
    test_rigid_motion.cpp
    test_normalization.cpp
    test_rig_file.cpp
    test_pose_refinement.cpp
  LIBS pm_engine
  LABELS engine)
