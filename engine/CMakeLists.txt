# The engine: estimator, calibration, marking and simulator. OpenCV + Eigen, no Qt.
panelmark_library(pm_engine
  SOURCES
    geometry/camera.cpp
    geometry/stereo_rig.cpp
    geometry/rig_file.cpp
    geometry/epipolar.cpp
    geometry/triangulation.cpp
    geometry/rigid_motion.cpp
    geometry/normalization.cpp
    station/default_rigs.cpp
  PUBLIC_LIBS
    Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads
)
target_include_directories(pm_engine SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(pm_engine PUBLIC PANELMARK_VERSION="${PROJECT_VERSION}")
# OpenCV and Eigen headers dominate compile time on two cores.
target_precompile_headers(pm_engine PRIVATE <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp>)
