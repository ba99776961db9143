#pragma once
/// Thresholds below which a loop runs on one thread: forking a team for a
/// few thousand cheap iterations costs more than it saves, and on an
/// oversubscribed machine spinning idle threads slow small scenes by 10-50x.
/// Serial or parallel, every loop writes only its own items, so results do
/// not depend on the choice.

#include <pdem/parallel/communicator.hpp>
#include <pdem/parallel/exact_sum.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdem::detail {

/// Cheap per-item loops (kicks, drifts, checks, contact pairs).
inline constexpr std::size_t omp_min_items = 4096;
/// Per-node loops over bonds (about 100 bonds per node).
inline constexpr std::size_t omp_min_bond_nodes = 256;

/// The threads a parallel region would get here (1 without OpenMP).
inline int max_threads() noexcept {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// This thread's number in its team (0 outside a parallel region or
/// without OpenMP).
inline int thread_num() noexcept {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// K sums over i in [0, n) of f(i, acc) (which adds into acc), in fixed
/// blocks summed in order: the result does not depend on the thread count.
template <int K, class F>
std::array<double, K> fixed_order_sums(std::size_t n, F&& f) {
  constexpr std::size_t B = 2048;
  const std::size_t nb = (n + B - 1) / B;
  std::vector<std::array<double, K>> part(nb, std::array<double, K>{});
#pragma omp parallel for if (n > omp_min_items) schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    std::array<double, K> acc{};
    for (std::size_t i = b * B; i < std::min(n, (b + 1) * B); ++i) f(i, acc);
    part[b] = acc;
  }
  std::array<double, K> s{};
  for (const auto& p : part)
    for (int c = 0; c < K; ++c) s[std::size_t(c)] += p[std::size_t(c)];
  return s;
}

/// The same over rows i in [0, n) with ascending keys key(i): the blocks
/// are the rows whose keys share key / 2048, so rows that add nothing (open
/// pairs, far wall entries) can come and go without regrouping the sum.
template <int K, class Key, class F>
std::array<double, K> fixed_order_sums_keyed(std::size_t n, Key&& key, F&& f) {
  constexpr std::size_t B = 2048;
  std::vector<std::size_t> start;
  for (std::size_t i = 0; i < n; ++i)
    if (i == 0 || key(i) / B != key(i - 1) / B) start.push_back(i);
  start.push_back(n);
  const std::size_t nb = start.size() - 1;
  std::vector<std::array<double, K>> part(nb, std::array<double, K>{});
#pragma omp parallel for if (n > omp_min_items) schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    std::array<double, K> acc{};
    for (std::size_t i = start[b]; i < start[b + 1]; ++i) f(i, acc);
    part[b] = acc;
  }
  std::array<double, K> s{};
  for (const auto& p : part)
    for (int c = 0; c < K; ++c) s[std::size_t(c)] += p[std::size_t(c)];
  return s;
}

/// K exact sums (parallel::ExactSum) over the items i in [0, n) with
/// take(i), each item's terms first added in double into a zeroed acc by
/// f(i, acc): the result does not depend on the thread count, nor on which
/// ranks hold which items (reduce_exact merges the ranks' sums).
template <int K, class Take, class F>
std::array<parallel::ExactSum, K> exact_sums(std::size_t n, Take&& take, F&& f) {
  constexpr std::size_t B = 2048;
  const std::size_t nb = (n + B - 1) / B;
  std::vector<std::array<parallel::ExactSum, K>> part(nb);
#pragma omp parallel for if (n > omp_min_items) schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    for (std::size_t i = b * B; i < std::min(n, (b + 1) * B); ++i) {
      if (!take(i)) continue;
      std::array<double, K> acc{};
      f(i, acc);
      for (int c = 0; c < K; ++c)
        if (acc[std::size_t(c)] != 0.0) part[b][std::size_t(c)].add(acc[std::size_t(c)]);
    }
  }
  std::array<parallel::ExactSum, K> s{};
  for (const auto& p : part)
    for (int c = 0; c < K; ++c) s[std::size_t(c)].merge(p[std::size_t(c)]);
  return s;
}

/// The same over the nodes of `spans`, ranges [spans[2k], spans[2k + 1])
/// in ascending order (NodeState::spans: a distributed rank's own nodes),
/// or over every i in [0, n) when `spans` is empty: a rank walks its own
/// nodes, not all n, and gets the sums exact_sums(n, own, f) gives. Each
/// thread adds into its own accumulators (an exact sum does not depend on
/// the grouping), over pieces of at most 512 nodes, when there are more
/// than `min_parallel` nodes (omp_min_bond_nodes for per-node bond loops).
template <int K, class F>
std::array<parallel::ExactSum, K> exact_sums_in(std::size_t n, const std::vector<index_t>& spans, F&& f,
                                                std::size_t min_parallel = omp_min_items) {
  constexpr std::size_t B = 512;
  std::vector<std::array<std::size_t, 2>> piece;
  std::size_t items = 0;
  auto cut = [&](std::size_t a, std::size_t b) {
    items += b - a;
    for (; a < b; a += B) piece.push_back({a, std::min(b, a + B)});
  };
  if (spans.empty()) cut(0, n);
  for (std::size_t k = 0; k + 1 < spans.size(); k += 2) cut(std::size_t(spans[k]), std::size_t(spans[k + 1]));
  const bool par = items > min_parallel;
  std::vector<std::array<parallel::ExactSum, K>> part(std::size_t(par ? max_threads() : 1));
#pragma omp parallel for if (par) schedule(static)
  for (std::size_t b = 0; b < piece.size(); ++b) {
    std::array<parallel::ExactSum, K>& mine = part[par ? std::size_t(thread_num()) : 0];
    for (std::size_t i = piece[b][0]; i < piece[b][1]; ++i) {
      std::array<double, K> acc{};
      f(i, acc);
      for (int c = 0; c < K; ++c)
        if (acc[std::size_t(c)] != 0.0) mine[std::size_t(c)].add(acc[std::size_t(c)]);
    }
  }
  std::array<parallel::ExactSum, K> s{};
  for (const auto& p : part)
    for (int c = 0; c < K; ++c) s[std::size_t(c)].merge(p[std::size_t(c)]);
  return s;
}

/// The values of K exact sums, merged over the ranks of `comm` first (one
/// integer reduction; collective) unless it is null.
template <std::size_t K>
std::array<double, K> reduce_exact(std::array<parallel::ExactSum, K>& s, parallel::Communicator* comm) {
  if (comm) {
    constexpr std::size_t S = parallel::ExactSum::state_size;
    std::vector<std::int64_t> v(K * S);
    for (std::size_t c = 0; c < K; ++c) {
      const auto st = s[c].state();
      std::copy(st.begin(), st.end(), v.begin() + std::ptrdiff_t(c * S));
    }
    comm->allreduce_sum(v);
    for (std::size_t c = 0; c < K; ++c) {
      std::array<std::int64_t, S> st{};
      std::copy(v.begin() + std::ptrdiff_t(c * S), v.begin() + std::ptrdiff_t((c + 1) * S), st.begin());
      s[c] = parallel::ExactSum::from_state(st);
    }
  }
  std::array<double, K> r{};
  for (std::size_t c = 0; c < K; ++c) r[c] = s[c].value();
  return r;
}

/// The i in [0, n) with pred(i), ascending, into `out` (cleared first):
/// fixed blocks each fill their own list of `scratch` (kept between calls,
/// so a call allocates only when a list outgrows what it held), joined in
/// block order, so the list does not depend on the thread count.
template <class Index, class Pred>
void collect_if(std::size_t n, Pred&& pred, std::vector<Index>& out, std::vector<std::vector<Index>>& scratch) {
  constexpr std::size_t B = 2048;
  const std::size_t nb = (n + B - 1) / B;
  if (scratch.size() < nb) scratch.resize(nb);
#pragma omp parallel for if (n > omp_min_items) schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<Index>& l = scratch[b];
    l.clear();
    for (std::size_t i = b * B; i < std::min(n, (b + 1) * B); ++i)
      if (pred(i)) l.push_back(Index(i));
  }
  out.clear();
  for (std::size_t b = 0; b < nb; ++b) out.insert(out.end(), scratch[b].begin(), scratch[b].end());
}

}  // namespace pdem::detail
