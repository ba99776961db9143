#pragma once
/// Four-value records and their transpose into columns: how the bond
/// loop's load variant without gathers reads a neighbour's (u, V) and a
/// bond offset's (n, 1/|xi|) with one vector load each instead of four
/// scalar ones (docs/performance.md, "One build, every x86 core"). Only
/// data moves here, no arithmetic, so the SIMD and the scalar copies give
/// the same bits.

#include <pdem/detail/inline.hpp>

#include <cstddef>

#if defined(__AVX__) || defined(__SSE__)
#include <immintrin.h>
#endif

namespace pdem::detail {

/// Four values of one node, aligned to their size so that a record is one
/// aligned vector load (32 bytes in double, 16 in float).
template <class T>
struct alignas(4 * sizeof(T)) Record4 {
  T v[4];
};

/// For q < m: col[c][q] = rec[idx[q]].v[c], c = 0..3. With AVX (double) or
/// SSE (float) four records are loaded whole and transposed in registers;
/// otherwise, and for the last m % 4, one value at a time
/// (tests/solver/kernel_loads_test.cpp checks it against this definition).
template <class T, class I>
PDEM_ALWAYS_INLINE void transpose_records(const Record4<T>* __restrict rec, const I* __restrict idx, int m,
                                          T* __restrict c0, T* __restrict c1, T* __restrict c2,
                                          T* __restrict c3) noexcept {
  int q = 0;
#if defined(__AVX__)
  if constexpr (sizeof(T) == 8) {
    for (; q + 4 <= m; q += 4) {
      const __m256d a = _mm256_load_pd(reinterpret_cast<const double*>(rec + idx[q]));
      const __m256d b = _mm256_load_pd(reinterpret_cast<const double*>(rec + idx[q + 1]));
      const __m256d c = _mm256_load_pd(reinterpret_cast<const double*>(rec + idx[q + 2]));
      const __m256d d = _mm256_load_pd(reinterpret_cast<const double*>(rec + idx[q + 3]));
      const __m256d ab0 = _mm256_unpacklo_pd(a, b), ab1 = _mm256_unpackhi_pd(a, b);  // a0 b0 a2 b2, a1 b1 a3 b3
      const __m256d cd0 = _mm256_unpacklo_pd(c, d), cd1 = _mm256_unpackhi_pd(c, d);
      _mm256_storeu_pd(reinterpret_cast<double*>(c0 + q), _mm256_permute2f128_pd(ab0, cd0, 0x20));
      _mm256_storeu_pd(reinterpret_cast<double*>(c1 + q), _mm256_permute2f128_pd(ab1, cd1, 0x20));
      _mm256_storeu_pd(reinterpret_cast<double*>(c2 + q), _mm256_permute2f128_pd(ab0, cd0, 0x31));
      _mm256_storeu_pd(reinterpret_cast<double*>(c3 + q), _mm256_permute2f128_pd(ab1, cd1, 0x31));
    }
  }
#endif
#if defined(__SSE__)
  if constexpr (sizeof(T) == 4) {
    for (; q + 4 <= m; q += 4) {
      __m128 a = _mm_load_ps(reinterpret_cast<const float*>(rec + idx[q]));
      __m128 b = _mm_load_ps(reinterpret_cast<const float*>(rec + idx[q + 1]));
      __m128 c = _mm_load_ps(reinterpret_cast<const float*>(rec + idx[q + 2]));
      __m128 d = _mm_load_ps(reinterpret_cast<const float*>(rec + idx[q + 3]));
      _MM_TRANSPOSE4_PS(a, b, c, d);
      _mm_storeu_ps(reinterpret_cast<float*>(c0 + q), a);
      _mm_storeu_ps(reinterpret_cast<float*>(c1 + q), b);
      _mm_storeu_ps(reinterpret_cast<float*>(c2 + q), c);
      _mm_storeu_ps(reinterpret_cast<float*>(c3 + q), d);
    }
  }
#endif
  for (; q < m; ++q) {
    const Record4<T>& r = rec[idx[q]];
    c0[q] = r.v[0];
    c1[q] = r.v[1];
    c2[q] = r.v[2];
    c3[q] = r.v[3];
  }
}

}  // namespace pdem::detail
