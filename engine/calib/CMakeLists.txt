target_sources(pm_engine PRIVATE
  checkerboard.cpp
  coverage.cpp
  intrinsics_calibration.cpp
  opencv_conversions.cpp
  sample_epipolar_error.cpp
  stereo_calibration.cpp
  view_rejection.cpp
)
