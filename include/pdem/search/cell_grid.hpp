#pragma once
/// The cell grid shared by the neighbour search, the scene and the contact
/// detection.

#include <pdem/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace pdem {

/// A cell grid of edge >= cut over point positions x(i) [m], the grid of
/// every fixed point set in the library: the families (CellListSearch),
/// the scene's overlap check between lattice bodies and the contact lists
/// (detail::ContactEngine); Scene's checks against DEM spheres, which
/// insert one point at a time, use detail::PointHash instead. Dense (counting
/// sort) when it is not much larger than the points, else sorted cell keys
/// (fragments flying apart make the box huge but the occupied cells few).
/// Positions outside the box of the build are clamped to its edge cells,
/// which keeps neighbours in neighbouring cells. visit(x, f) calls f(j) for
/// every point j in the 27 cells around x: every point within `cut` of x,
/// and others (callers test the distance).
struct CellGrid {
  double lo[3] = {0, 0, 0};
  long long dim[3] = {1, 1, 1};
  double cut = 1.0;
  bool dense = true;
  std::vector<offset_t> start;  // dense: cell starts
  std::vector<long long> skey;  // sparse: sorted keys of `node`
  std::vector<index_t> node;    // node ids ordered by cell, then as given

  long long cell(const double x[3]) const {
    long long c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp((long long)std::floor((x[k] - lo[k]) / cut), 0LL, dim[k] - 1);
    return c[0] + dim[0] * (c[1] + dim[1] * c[2]);
  }
  std::pair<std::size_t, std::size_t> range(long long q) const {
    if (dense) return {std::size_t(start[std::size_t(q)]), std::size_t(start[std::size_t(q) + 1])};
    const auto r = std::equal_range(skey.begin(), skey.end(), q);
    return {std::size_t(r.first - skey.begin()), std::size_t(r.second - skey.begin())};
  }
  /// Builds over `nodes` (positions x(i) -> double[3]) with the box of
  /// `box_nodes` (the sparse layout is forced with `sparse`).
  template <class X>
  void build(const std::vector<index_t>& nodes, X&& x, double edge, bool sparse, const CellGrid* box) {
    cut = edge;
    if (box) {
      for (int k = 0; k < 3; ++k) lo[k] = box->lo[k], dim[k] = box->dim[k];
    } else {
      double hi[3] = {-1e300, -1e300, -1e300};
      for (int k = 0; k < 3; ++k) lo[k] = 1e300;
      for (index_t i : nodes) {
        const auto p = x(i);
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
      }
      for (int k = 0; k < 3; ++k)
        dim[k] = nodes.empty() ? 1 : std::max(1LL, (long long)std::floor((hi[k] - lo[k]) / cut) + 1);
    }
    const double ncell = double(dim[0]) * double(dim[1]) * double(dim[2]);
    dense = !sparse && ncell <= 8.0 * double(nodes.size()) + 4096.0;
    const std::size_t m = nodes.size();
    std::vector<long long> key(m);
    for (std::size_t a = 0; a < m; ++a) {
      const auto p = x(nodes[a]);
      key[a] = cell(p.data());
    }
    node.resize(m);
    start.clear();
    skey.clear();
    if (dense) {
      start.assign(std::size_t(ncell) + 1, 0);
      for (std::size_t a = 0; a < m; ++a) ++start[std::size_t(key[a]) + 1];
      for (std::size_t q = 0; q + 1 < start.size(); ++q) start[q + 1] += start[q];
      std::vector<offset_t> fill(start.begin(), start.end() - 1);
      for (std::size_t a = 0; a < m; ++a) node[std::size_t(fill[std::size_t(key[a])]++)] = nodes[a];
    } else {
      std::vector<std::size_t> ord(m);
      for (std::size_t a = 0; a < m; ++a) ord[a] = a;
      std::sort(ord.begin(), ord.end(), [&](std::size_t p, std::size_t q) {
        return key[p] != key[q] ? key[p] < key[q] : p < q;
      });
      skey.resize(m);
      for (std::size_t a = 0; a < m; ++a) node[a] = nodes[ord[a]], skey[a] = key[ord[a]];
    }
  }
  /// Calls f(j) for every listed node j in the cells around position x.
  template <class F>
  void visit(const double x[3], F&& f) const {
    long long c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp((long long)std::floor((x[k] - lo[k]) / cut), 0LL, dim[k] - 1);
    for (long long z = std::max(0LL, c[2] - 1); z <= std::min(dim[2] - 1, c[2] + 1); ++z)
      for (long long y = std::max(0LL, c[1] - 1); y <= std::min(dim[1] - 1, c[1] + 1); ++y)
        for (long long xx = std::max(0LL, c[0] - 1); xx <= std::min(dim[0] - 1, c[0] + 1); ++xx) {
          const auto [e0, e1] = range(xx + dim[0] * (y + dim[1] * z));
          for (std::size_t e = e0; e < e1; ++e) f(node[e]);
        }
  }
};

}  // namespace pdem
