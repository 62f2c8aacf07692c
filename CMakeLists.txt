cmake_minimum_required(VERSION 3.25)
project(Panelmark VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Stereo tracking and defect marking station for car body panels")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(PANELMARK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PANELMARK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PANELMARK_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(PANELMARK_BUILD_GUI "Build the Qt6 desktop application" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/PanelmarkTargets.cmake)

# OpenCV components are listed one by one: highgui would pull Qt5 into our Qt6 process.
find_package(OpenCV 4.5 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video features2d videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(engine)
add_subdirectory(db)
add_subdirectory(apps)

if(PANELMARK_BUILD_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGLWidgets Charts LinguistTools Test)
  find_package(MPI COMPONENTS C)  # Debian's VTK::mpi links MPI::MPI_C: find it before VTK
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel RenderingCore RenderingOpenGL2 RenderingFreeType
    InteractionStyle RenderingAnnotation FiltersSources FiltersCore)
  add_subdirectory(gui)
endif()

if(PANELMARK_BUILD_TESTS OR PANELMARK_BUILD_BENCH)
  include(cmake/RenderSourceStamp.cmake)
endif()

if(PANELMARK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(PANELMARK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
