#pragma once
/// Helpers for kernels that come in two variants chosen at run time on the
/// machine that runs them (docs/performance.md, "One build, every x86
/// core").

#include <chrono>

namespace pdem::detail {

/// Wall-clock seconds that f() takes.
template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Hides v from the optimiser: a loop that calls this is not vectorised,
/// so its loads stay scalar loads (no gather instructions) under every
/// -march and -mtune, with GCC and Clang alike.
template <class V>
inline void opaque(V& v) noexcept {
#if defined(__GNUC__)
  asm("" : "+r"(v));
#else
  (void)v;
#endif
}

}  // namespace pdem::detail
