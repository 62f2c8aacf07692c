target_sources(pm_engine PRIVATE
  camera.cpp
  stereo_rig.cpp
  rig_file.cpp
  epipolar.cpp
  triangulation.cpp
  rigid_motion.cpp
  normalization.cpp
  pose_refinement.cpp
)
