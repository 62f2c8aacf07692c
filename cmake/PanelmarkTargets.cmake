# Shared compile settings for Panelmark's own targets (not for third-party code).

function(panelmark_target_defaults target)
  # Designated initializers deliberately leave defaulted fields out. -Wrestrict: GCC 12 at -O3
  # reports std::string assignments from literals falsely (GCC bug 105329).
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror
                         -Wno-missing-field-initializers -Wno-restrict)
  # Eigen's fixed-size vectorisation is fine with C++17 aligned new; nothing to do.
  if(PANELMARK_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# A library of ours: sources, public include root = the repository root so that includes read
# "engine/geometry/camera.h".
function(panelmark_library target)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${target} STATIC ${ARG_SOURCES})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  panelmark_target_defaults(${target})
endfunction()

# A GoogleTest executable registered with CTest, one test per TEST().
function(panelmark_test target)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  panelmark_target_defaults(${target})
  pm_render_stamp_user(${target})  # render_source_stamp.h names the shared simulator renders
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # gtest_discover_tests flattens PROPERTIES into one list (CMake issue 17812), so a label list
  # "engine;sim" made "sim" a property name and swallowed the ENVIRONMENT after it: the tests ran
  # without PANELMARK_BIN, rendered into a cache shared by every checkout on the machine, and
  # only the first label was set. One label joined with '-' ("engine-sim") keeps every name
  # selectable, since ctest -L matches a regular expression (ctest -L sim, -L engine).
  string(REPLACE ";" "-" labels "${ARG_LABELS}")
  gtest_discover_tests(${target}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${labels}"
               ENVIRONMENT "PANELMARK_BIN=${CMAKE_BINARY_DIR}/bin"
    DISCOVERY_TIMEOUT 60)
endfunction()
