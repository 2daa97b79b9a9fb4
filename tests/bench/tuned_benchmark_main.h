#pragma once
// Google Benchmark's main with the facefarm executable's allocator tuning
// (renderer/farm/malloc_tuning.h) applied first, so the figures are a render process's.
#include <benchmark/benchmark.h>

#include "renderer/farm/malloc_tuning.h"

#define FACEFARM_TUNED_BENCHMARK_MAIN()                              \
  int main(int argc, char** argv) {                                  \
    facefarm::reexec_with_malloc_tuning(argv);                       \
    benchmark::Initialize(&argc, argv);                              \
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1; \
    benchmark::RunSpecifiedBenchmarks();                             \
    benchmark::Shutdown();                                           \
    return 0;                                                        \
  }
