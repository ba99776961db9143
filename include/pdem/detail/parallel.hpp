#pragma once
/// Thresholds below which a loop runs on one thread: forking a team for a
/// few thousand cheap iterations costs more than it saves, and on an
/// oversubscribed machine spinning idle threads slow small scenes by 10-50x.
/// Serial or parallel, every loop writes only its own items, so results do
/// not depend on the choice.

#include <cstddef>

namespace pdem::detail {

/// Cheap per-item loops (kicks, drifts, checks, contact pairs).
inline constexpr std::size_t omp_min_items = 4096;
/// Per-node loops over bonds (about 100 bonds per node).
inline constexpr std::size_t omp_min_bond_nodes = 256;

}  // namespace pdem::detail
