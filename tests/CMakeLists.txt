include(GoogleTest)
# One folder per subsystem, each with its own CMakeLists.txt declaring panelmark_test()s.
foreach(dir engine/geometry engine/dataset engine/sim engine/calib engine/tracking engine/marking db apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
