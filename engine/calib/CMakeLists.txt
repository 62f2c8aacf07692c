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
  sls_mf_matching.cpp
  sls_link_session.cpp
  stereo_calibration.cpp
  view_rejection.cpp
  wand_calibration.cpp
  wand_detection.cpp
)
