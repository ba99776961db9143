#pragma once
/// Helpers shared by the benchmarks in bench/.

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdem_bench {

/// OpenMP threads for the next parallel regions (a no-op without OpenMP).
inline void set_threads(int t) {
#ifdef _OPENMP
  omp_set_num_threads(t);
#else
  (void)t;
#endif
}

}  // namespace pdem_bench
