include(GoogleTest)

panelmark_test(test_geometry
  SOURCES
    engine/geometry/test_camera.cpp
    engine/geometry/test_epipolar.cpp
    engine/geometry/test_triangulation.cpp
    engine/geometry/test_rigid_motion.cpp
    engine/geometry/test_normalization.cpp
    engine/geometry/test_rig_file.cpp
  LIBS pm_engine
  LABELS engine)

panelmark_test(test_cli
  SOURCES apps/test_cli.cpp
  LIBS pm_engine
  LABELS cli)
add_dependencies(test_cli panelmark)
