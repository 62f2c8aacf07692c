# The engine: estimator, calibration, marking and simulator. OpenCV + Eigen, no Qt.
# Each subsystem folder adds its sources to pm_engine with target_sources() in its own
# CMakeLists.txt, so subsystems can grow independently.
add_library(pm_engine STATIC)
target_include_directories(pm_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(pm_engine SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
find_package(nlohmann_json 3.10 REQUIRED)
target_link_libraries(pm_engine PUBLIC Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads
                      nlohmann_json::nlohmann_json)
target_compile_definitions(pm_engine PUBLIC PANELMARK_VERSION="${PROJECT_VERSION}")
panelmark_target_defaults(pm_engine)
# OpenCV and Eigen headers dominate compile time on two cores.
target_precompile_headers(pm_engine PRIVATE <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp>)

foreach(subsystem core geometry station dataset sim calib tracking marking)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${subsystem}/CMakeLists.txt)
    add_subdirectory(${subsystem})
  endif()
endforeach()
