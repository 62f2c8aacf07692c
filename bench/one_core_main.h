#pragma once
// The main() of the benchmarks whose targets issue 5 states "on one core": OpenCV would otherwise
// run parts of a frame (LK, the pyramids) on a second thread, which the CPU column does not count
// and which shrinks the wall time of the part supervised and plain tracking share (inflating the
// supervised/plain ratio).

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

namespace pm::bench {

inline int runOnOneCore(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace pm::bench
