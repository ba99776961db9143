#pragma once
/// Peridynamic families in compressed rows (CSR), and the rule that decides
/// who belongs to a family (docs/model.md 1).

#include <pdem/detail/parallel.hpp>
#include <pdem/errors.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <span>
#include <vector>

namespace pdem {

/// Reference points handed to a neighbour search: structure of arrays [m]
/// plus the body id of each point.
struct PointSet {
  std::span<const double> x, y, z;
  std::span<const int> body;
  std::size_t size() const noexcept { return x.size(); }
};

/// Bonds of every node as compressed rows: the family of node i is
/// `neighbors[offsets[i] .. offsets[i+1])`, sorted by index.
struct Families {
  std::vector<offset_t> offsets{0};  ///< row starts, size n + 1
  std::vector<index_t> neighbors;    ///< neighbour node of each directed bond

  std::size_t num_nodes() const noexcept { return offsets.size() - 1; }
  std::size_t num_bonds() const noexcept { return neighbors.size(); }
  std::span<const index_t> row(std::size_t i) const {
    return {neighbors.data() + offsets[i], std::size_t(offsets[i + 1] - offsets[i])};
  }
  friend bool operator==(const Families&, const Families&) = default;
};

namespace detail {

/// The one membership rule both searches apply: same body, not itself, and
/// |xi|^2 <= (delta (1 + 1e-9))^2 computed the same way for every pair, so
/// both searches produce the same families bit for bit.
struct FamilyRule {
  double r2;  ///< squared family radius [m^2]
  explicit FamilyRule(double delta) : r2(delta * (1.0 + 1e-9) * delta * (1.0 + 1e-9)) {
    require_positive("horizon delta", delta);
  }
  bool operator()(const PointSet& p, std::size_t i, std::size_t j) const {
    if (i == j || p.body[i] != p.body[j]) return false;
    const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
    return dx * dx + dy * dy + dz * dz <= r2;
  }
};

/// Builds CSR rows in parallel from a per-node candidate generator
/// `gen(i, out)` that appends candidate neighbours of i (any order, may
/// include non-members). Each thread fills a contiguous block of rows, so the
/// result is independent of the thread count.
template <class Gen>
Families build_rows(const PointSet& pts, double delta, Gen&& gen) {
  const FamilyRule rule(delta);
  const std::size_t n = pts.size();
  Families fam;
  fam.offsets.assign(n + 1, 0);
  const int nt = detail::max_threads();
  std::vector<std::vector<index_t>> block(nt);
#pragma omp parallel num_threads(nt)
  {
    const int t = detail::thread_num();
    const std::size_t b0 = n * t / nt, b1 = n * (t + 1) / nt;
    std::vector<index_t> cand;
    auto& out = block[t];
    out.reserve((b1 - b0) * 128);
    for (std::size_t i = b0; i < b1; ++i) {
      cand.clear();
      gen(i, cand);
      const std::size_t start = out.size();
      for (index_t j : cand)
        if (rule(pts, i, std::size_t(j))) out.push_back(j);
      std::sort(out.begin() + start, out.end());
      out.erase(std::unique(out.begin() + start, out.end()), out.end());
      fam.offsets[i + 1] = offset_t(out.size() - start);
    }
  }
  for (std::size_t i = 0; i < n; ++i) fam.offsets[i + 1] += fam.offsets[i];
  fam.neighbors.resize(std::size_t(fam.offsets[n]));
  for (int t = 0; t < nt; ++t) {
    const std::size_t b0 = n * t / nt;
    std::copy(block[t].begin(), block[t].end(), fam.neighbors.begin() + fam.offsets[b0]);
  }
  return fam;
}

}  // namespace detail
}  // namespace pdem
