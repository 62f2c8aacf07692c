# The stamp of the test render cache: a hash of every source the simulator is built from (its
# own folder, the geometry, station, dataset, core and calibration files it uses, the `sim`
# command) plus the compiler, flags and OpenCV version. Recomputed at build time when one of
# them changes (tests/engine/sim/render_cache.h; the tests and bench_setup read it).
# pm_render_stamp_user(target) gives a target the header.
file(GLOB_RECURSE PM_RENDER_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/engine/sim/*.h ${PROJECT_SOURCE_DIR}/engine/sim/*.cpp
  ${PROJECT_SOURCE_DIR}/engine/geometry/*.h ${PROJECT_SOURCE_DIR}/engine/geometry/*.cpp
  ${PROJECT_SOURCE_DIR}/engine/station/*.h ${PROJECT_SOURCE_DIR}/engine/station/*.cpp
  ${PROJECT_SOURCE_DIR}/engine/dataset/*.h ${PROJECT_SOURCE_DIR}/engine/dataset/*.cpp
  ${PROJECT_SOURCE_DIR}/engine/core/*.h ${PROJECT_SOURCE_DIR}/engine/core/*.cpp
  ${PROJECT_SOURCE_DIR}/engine/calib/*.h ${PROJECT_SOURCE_DIR}/engine/calib/*.cpp
  ${PROJECT_SOURCE_DIR}/apps/panelmark/commands/sim_command.cpp
  ${PROJECT_SOURCE_DIR}/apps/panelmark/cli.h ${PROJECT_SOURCE_DIR}/apps/panelmark/cli.cpp)
list(SORT PM_RENDER_SOURCES)
set(PM_RENDER_STAMP_HEADER ${CMAKE_BINARY_DIR}/generated/tests/render_source_stamp.h)
string(TOUPPER "${CMAKE_BUILD_TYPE}" pm_build_type)
set(pm_render_extra "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${pm_build_type}} OpenCV ${OpenCV_VERSION} ${PROJECT_VERSION} ${PANELMARK_SANITIZE}")
add_custom_command(OUTPUT ${PM_RENDER_STAMP_HEADER}
  COMMAND ${CMAKE_COMMAND} "-DOUT=${PM_RENDER_STAMP_HEADER}" "-DROOT=${PROJECT_SOURCE_DIR}"
          "-DFILES=${PM_RENDER_SOURCES}" "-DEXTRA=${pm_render_extra}"
          -P ${PROJECT_SOURCE_DIR}/cmake/render_source_stamp.cmake
  DEPENDS ${PM_RENDER_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/render_source_stamp.cmake
  COMMENT "Hashing the simulator's sources for the test render cache"
  VERBATIM)
add_custom_target(pm_render_source_stamp DEPENDS ${PM_RENDER_STAMP_HEADER})
function(pm_render_stamp_user target)
  target_include_directories(${target} PRIVATE ${CMAKE_BINARY_DIR}/generated)
  add_dependencies(${target} pm_render_source_stamp)
endfunction()
