#pragma once
/// Cell-list (lattice binning) neighbour search.

#include <pdem/search/families.hpp>

#include <cmath>

namespace pdem {

/// Neighbour search that bins points into cubic cells of edge `delta` and
/// tests the 27 surrounding cells. Linear in the number of points; the
/// default search policy.
struct CellListSearch {
  /// Families of radius `delta` [m] over `pts`.
  Families build(const PointSet& pts, double delta) const {
    const std::size_t n = pts.size();
    if (n == 0) return {};
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    const std::span<const double> c[3] = {pts.x, pts.y, pts.z};
    for (int k = 0; k < 3; ++k)
      for (double v : c[k]) {
        lo[k] = std::min(lo[k], v);
        hi[k] = std::max(hi[k], v);
      }
    const double cell = delta * (1.0 + 1e-6);
    long long dim[3];
    for (int k = 0; k < 3; ++k) dim[k] = std::max(1LL, (long long)std::floor((hi[k] - lo[k]) / cell) + 1);
    auto cell_of = [&](std::size_t i, int k) {
      return std::min(dim[k] - 1, (long long)std::floor((c[k][i] - lo[k]) / cell));
    };
    const long long ncell = dim[0] * dim[1] * dim[2];
    // Counting sort of points into cells (CSR of cells).
    std::vector<offset_t> start(std::size_t(ncell) + 1, 0);
    std::vector<long long> cid(n);
    for (std::size_t i = 0; i < n; ++i) {
      cid[i] = cell_of(i, 0) + dim[0] * (cell_of(i, 1) + dim[1] * cell_of(i, 2));
      ++start[std::size_t(cid[i]) + 1];
    }
    for (long long q = 0; q < ncell; ++q) start[q + 1] += start[q];
    std::vector<index_t> members(n);
    {
      std::vector<offset_t> fill(start.begin(), start.end() - 1);
      for (std::size_t i = 0; i < n; ++i) members[fill[cid[i]]++] = index_t(i);
    }
    return detail::build_rows(pts, delta, [&](std::size_t i, std::vector<index_t>& out) {
      const long long cx = cell_of(i, 0), cy = cell_of(i, 1), cz = cell_of(i, 2);
      for (long long z = std::max(0LL, cz - 1); z <= std::min(dim[2] - 1, cz + 1); ++z)
        for (long long y = std::max(0LL, cy - 1); y <= std::min(dim[1] - 1, cy + 1); ++y)
          for (long long x = std::max(0LL, cx - 1); x <= std::min(dim[0] - 1, cx + 1); ++x) {
            const long long q = x + dim[0] * (y + dim[1] * z);
            out.insert(out.end(), members.begin() + start[q], members.begin() + start[q + 1]);
          }
    });
  }
};

}  // namespace pdem
