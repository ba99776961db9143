#pragma once
// Sets the OpenMP thread count for the lifetime of the object (tests run
// physics on a fixed count; determinism tests compare counts).

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdem::test {

struct ThreadCount {
#ifdef _OPENMP
  int saved = omp_get_max_threads();
  explicit ThreadCount(int n) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(saved); }
#else
  explicit ThreadCount(int) {}
#endif
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;
};

}  // namespace pdem::test
