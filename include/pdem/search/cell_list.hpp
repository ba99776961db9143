#pragma once
/// Cell-list (lattice binning) neighbour search.

#include <pdem/search/cell_grid.hpp>
#include <pdem/search/families.hpp>

#include <array>
#include <vector>

namespace pdem {

/// Neighbour search that bins points into cubic cells of edge `delta`
/// (pdem::CellGrid) and tests the 27 surrounding cells. Linear in the number of points; the
/// default search policy.
struct CellListSearch {
  /// Families of radius `delta` [m] over `pts`.
  Families build(const PointSet& pts, double delta) const {
    const std::size_t n = pts.size();
    if (n == 0) return {};
    std::vector<index_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = index_t(i);
    auto x = [&pts](index_t i) {
      const std::size_t k = std::size_t(i);
      return std::array<double, 3>{pts.x[k], pts.y[k], pts.z[k]};
    };
    CellGrid grid;
    grid.build(all, x, delta * (1.0 + 1e-6), false, nullptr);
    return detail::build_rows(pts, delta, [&](std::size_t i, std::vector<index_t>& out) {
      const auto p = x(index_t(i));
      grid.visit(p.data(), [&out](index_t j) { out.push_back(j); });
    });
  }
};

}  // namespace pdem
