target_sources(pm_engine PRIVATE
  calibration_session.cpp
  checkerboard.cpp
  coverage.cpp
  intrinsics_calibration.cpp
  intrinsics_file.cpp
  opencv_conversions.cpp
  robot_calibration.cpp
  robot_poses.cpp
  sample_epipolar_error.cpp
  sls_link.cpp
  stereo_calibration.cpp
  view_rejection.cpp
  wand_calibration.cpp
  wand_detection.cpp
)
