#pragma once
/// KD-tree neighbour search on nanoflann (the only header that includes it).

#include <pdem/search/families.hpp>

#include <nanoflann.hpp>

namespace pdem {

namespace detail {
// nanoflann dataset adaptor over a PointSet (structure of arrays).
struct PointSetAdaptor {
  const PointSet* p;
  std::size_t kdtree_get_point_count() const { return p->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return d == 0 ? p->x[i] : (d == 1 ? p->y[i] : p->z[i]); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
}  // namespace detail

/// Neighbour search with a nanoflann (1.4) KD-tree radius query per node.
/// Produces the same families as CellListSearch (tested); useful for
/// irregular point sets.
struct KdTreeSearch {
  std::size_t leaf_size = 16;  ///< nanoflann leaf size

  Families build(const PointSet& pts, double delta) const {
    if (pts.size() == 0) return {};
    detail::PointSetAdaptor ad{&pts};
    using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, detail::PointSetAdaptor>,
                                                     detail::PointSetAdaptor, 3, index_t>;
    Tree tree(3, ad, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size));
    tree.buildIndex();
    // nanoflann's L2 radius is squared; widen it slightly and let the shared
    // FamilyRule decide membership exactly.
    const double r2 = delta * delta * (1.0 + 1e-6);
    return detail::build_rows(pts, delta, [&](std::size_t i, std::vector<index_t>& out) {
      thread_local std::vector<std::pair<index_t, double>> hits;
      const double q[3] = {pts.x[i], pts.y[i], pts.z[i]};
      tree.radiusSearch(q, r2, hits, nanoflann::SearchParams(32, 0.0f, false));
      for (const auto& h : hits) out.push_back(h.first);
    });
  }
};

}  // namespace pdem
