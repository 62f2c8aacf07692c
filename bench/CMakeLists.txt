# Google Benchmark executables; not part of ctest. Run: build/bin/bench_<name>
function(panelmark_bench target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE pm_engine benchmark::benchmark)
  panelmark_target_defaults(${target})
endfunction()

panelmark_bench(bench_geometry bench_geometry.cpp)
panelmark_bench(bench_setup bench_setup.cpp)
pm_render_stamp_user(bench_setup)  # its renders share the tests' cache
panelmark_bench(bench_detection bench_detection.cpp)
panelmark_bench(bench_tracking bench_tracking.cpp)
panelmark_bench(bench_sim bench_sim.cpp)
panelmark_bench(bench_store bench_store.cpp)
target_link_libraries(bench_store PRIVATE pm_db)
panelmark_bench(bench_calib bench_calib.cpp)
