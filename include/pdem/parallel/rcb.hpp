#pragma once
/// Recursive coordinate bisection (RCB) of weighted points into parts of
/// equal weight: the decomposition a distributed run gives its ranks
/// (weights: each node's bond count plus one, so that ranks get equal bond
/// work). Serial and deterministic: the same points and weights give the
/// same parts whatever their input order, so every rank computes the same
/// decomposition without communicating.
///
/// Each split cuts the current set's longest bounding-box side by a plane
/// between two distinct coordinate values (never through a lattice layer),
/// at the cut whose weight below is nearest to the share of the parts on
/// that side (k1 = k / 2 of k parts); ties go to the lower cut. A part is
/// therefore a box, the parts' boxes do not overlap, and on a lattice the
/// imbalance of one split is at most one layer's weight.
///
/// @code
/// std::vector<double> w(s.num_nodes());
/// for (std::size_t i = 0; i < w.size(); ++i) w[i] = 1.0 + double(s.families().row(i).size());
/// const auto p = pdem::parallel::rcb(x, y, z, w, 4);   // p.owner[i] in 0..3
/// @endcode

#include <pdem/errors.hpp>
#include <pdem/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <span>
#include <string>
#include <vector>

namespace pdem::parallel {

/// The largest of the parts' weights over their mean (1 = perfect balance;
/// 1 when they are all zero).
inline double max_over_mean(std::span<const double> weight) {
  double total = 0.0, worst = 0.0;
  for (double w : weight) total += w, worst = std::max(worst, w);
  return total > 0.0 ? worst * double(weight.size()) / total : 1.0;
}

/// A decomposition: the part of each point, and per part its weight and the
/// box of its points.
struct Partition {
  std::vector<int> owner;                       ///< part of point i, in [0, parts)
  std::vector<double> weight;                   ///< total weight of each part
  std::vector<std::array<double, 3>> lo, hi;    ///< bounding box of each part's points [m]
  int parts() const noexcept { return int(weight.size()); }
  /// Largest part weight over the mean (1 = perfect balance).
  double imbalance() const { return max_over_mean(weight); }
};

namespace detail {

struct RcbInput {
  std::array<std::span<const double>, 3> x;
  std::span<const double> w;
  double trim = 0.0;  // weight fraction at each end the choice of the axis ignores
};

// The extent along axis c of the points idx[a, b) that hold the central
// 1 - 2 trim of their weight (the whole box for trim = 0).
inline double central_extent(const RcbInput& in, const std::vector<std::size_t>& idx, std::size_t a, std::size_t b,
                             int c) {
  const auto& xc = in.x[std::size_t(c)];
  double lo = xc[idx[a]], hi = lo;
  if (in.trim <= 0.0) {
    for (std::size_t q = a; q < b; ++q) lo = std::min(lo, xc[idx[q]]), hi = std::max(hi, xc[idx[q]]);
    return hi - lo;
  }
  std::vector<std::size_t> o(idx.begin() + std::ptrdiff_t(a), idx.begin() + std::ptrdiff_t(b));
  std::sort(o.begin(), o.end(), [&](std::size_t i, std::size_t j) { return xc[i] < xc[j] || (xc[i] == xc[j] && i < j); });
  double total = 0.0;
  for (std::size_t i : o) total += in.w[i];
  const double cut_lo = in.trim * total, cut_hi = (1.0 - in.trim) * total;
  double below = 0.0;
  bool found_lo = false;
  for (std::size_t i : o) {
    below += in.w[i];
    if (!found_lo && below >= cut_lo) lo = xc[i], found_lo = true;
    if (below >= cut_hi) {
      hi = xc[i];
      break;
    }
  }
  return hi - lo;
}

/// Each node's live work in bond updates: 1 + the bonds the bond loop
/// evaluates for it + `contact_weight` times its touching contacts of the
/// last evaluation (pair rows it heads, wall entries). The loop evaluates
/// a broken bond as it does an intact one (its force is 0): on the
/// lattice (node_rows() not empty) every bond of the row; off it, every
/// bond of a node with an intact one (a node whose bonds are all broken
/// is skipped). Until session 22 this counted the intact bonds alone, and
/// a cracked rank looked lighter than it ran: crushable_stack's one cut
/// on 2 ranks, from 1.075 to 1.002 by that count, made the steps after it
/// slower. Current for the nodes this rank owns (and for all after
/// Solver::gather_state()).
template <class S>
std::vector<double> live_work(const S& s, double contact_weight) {
  const std::size_t n = s.num_nodes();
  std::vector<double> w(n);
  const auto& intact = s.intact_bonds();
  const auto& off = s.families().offsets;
  const bool lattice = !s.node_rows().empty();
  for (std::size_t i = 0; i < n; ++i)
    w[i] = 1.0 + (lattice || intact[i] > 0 ? double(off[i + 1] - off[i]) : 0.0);
  if (contact_weight > 0.0)
    for (std::size_t r = 0; r < s.num_contact_rows(); ++r) {
      const std::size_t i = s.contact_row_key(r) % n;
      s.visit_contact_row(r, [&](auto&&...) { w[i] += contact_weight; });
    }
  return w;
}

// Splits points idx (any order) into parts [p0, p0 + k).
inline void rcb_split(const RcbInput& in, std::vector<std::size_t>& idx, std::size_t a, std::size_t b, int p0, int k,
                      Partition& out) {
  if (k == 1) {
    double wsum = 0.0;
    std::array<double, 3> lo{}, hi{};
    for (int c = 0; c < 3; ++c) lo[c] = in.x[c][idx[a]], hi[c] = lo[c];
    // In a fixed order (by point index), so the weight's bits do not depend
    // on how the points came in.
    std::sort(idx.begin() + std::ptrdiff_t(a), idx.begin() + std::ptrdiff_t(b));
    for (std::size_t q = a; q < b; ++q) {
      const std::size_t i = idx[q];
      out.owner[i] = p0;
      wsum += in.w[i];
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], in.x[c][i]), hi[c] = std::max(hi[c], in.x[c][i]);
    }
    out.weight[std::size_t(p0)] = wsum;
    out.lo[std::size_t(p0)] = lo;
    out.hi[std::size_t(p0)] = hi;
    return;
  }
  // The longest side of the set's box, or of the box of its central
  // weight (trim > 0), ties: the lowest axis.
  int axis = 0;
  {
    double best = -1.0;
    for (int c = 0; c < 3; ++c) {
      const double ext = central_extent(in, idx, a, b, c);
      if (ext > best) best = ext, axis = c;
    }
  }
  const auto& xa = in.x[std::size_t(axis)];
  // Sorted along the axis, ties by point index: an order of the points
  // themselves, not of their input.
  std::sort(idx.begin() + std::ptrdiff_t(a), idx.begin() + std::ptrdiff_t(b), [&](std::size_t i, std::size_t j) {
    return xa[i] < xa[j] || (xa[i] == xa[j] && i < j);
  });
  const int k1 = k / 2;
  double total = 0.0;
  for (std::size_t q = a; q < b; ++q) total += in.w[idx[q]];
  const double target = total * double(k1) / double(k);
  // Candidate cuts: between q - 1 and q where the coordinate changes, each
  // side keeping at least as many points as it has parts.
  std::size_t cut = 0;
  double below = 0.0, best = INFINITY;
  for (std::size_t q = a + 1; q < b; ++q) {
    below += in.w[idx[q - 1]];
    if (xa[idx[q]] == xa[idx[q - 1]]) continue;
    if (q - a < std::size_t(k1) || b - q < std::size_t(k - k1)) continue;
    const double miss = std::abs(below - target);
    if (miss < best) best = miss, cut = q;
  }
  if (cut == 0)
    throw InvalidArgument("parallel::rcb parts", std::to_string(k),
                          "more parts than distinct positions along the longest side of a subset of " +
                              std::to_string(b - a) + " points");
  rcb_split(in, idx, a, cut, p0, k1, out);
  rcb_split(in, idx, cut, b, p0 + k1, k - k1, out);
}

}  // namespace detail

/// Splits the points (x[i], y[i], z[i]) [m] of weights w[i] > 0 into
/// `parts` boxes of equal weight (see the file comment). With `trim` in
/// (0, 0.5), each split chooses its axis by the box of the central
/// 1 - 2 trim of the set's weight instead of the whole box: a few points
/// far out (debris flown off a body) then do not turn the cut from across
/// the body to along it. Throws pdem::InvalidArgument naming the parameter when the sizes
/// differ, a weight or coordinate is not finite (or a weight not
/// positive), parts < 1, trim is outside [0, 0.5), or there are fewer
/// distinct positions than parts to cut between.
inline Partition rcb(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                     std::span<const double> w, int parts, double trim = 0.0) {
  if (!(trim >= 0.0 && trim < 0.5))
    throw InvalidArgument("parallel::rcb trim", std::to_string(trim), "must be in [0, 0.5)");
  const std::size_t n = x.size();
  if (y.size() != n || z.size() != n || w.size() != n)
    throw InvalidArgument("parallel::rcb sizes", std::to_string(n) + ", " + std::to_string(y.size()) + ", " +
                                                     std::to_string(z.size()) + ", " + std::to_string(w.size()),
                          "x, y, z and w need one entry per point");
  if (parts < 1) throw InvalidArgument("parallel::rcb parts", std::to_string(parts), "must be >= 1");
  if (n < std::size_t(parts))
    throw InvalidArgument("parallel::rcb parts", std::to_string(parts),
                          "more parts than points (" + std::to_string(n) + "): a part would hold no node");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i])))
      throw InvalidArgument("parallel::rcb point " + std::to_string(i), "(" + std::to_string(x[i]) + ", " +
                                std::to_string(y[i]) + ", " + std::to_string(z[i]) + ")", "must be finite");
    if (!(std::isfinite(w[i]) && w[i] > 0.0))
      throw InvalidArgument("parallel::rcb weight " + std::to_string(i), std::to_string(w[i]), "must be finite and > 0");
  }
  Partition out;
  out.owner.assign(n, -1);
  out.weight.assign(std::size_t(parts), 0.0);
  out.lo.assign(std::size_t(parts), {});
  out.hi.assign(std::size_t(parts), {});
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), std::size_t(0));
  detail::rcb_split({{x, y, z}, w, trim}, idx, 0, n, 0, parts, out);
  return out;
}

/// The bisection of a distributed run (docs/scaling.md): the nodes of the
/// solver `s` (reference positions), weighted by their bond counts so that
/// the parts have equal bond work, cut across the lattice rows only. Rows
/// run along x, the lattice's fill order, and a row split between parts
/// would be evaluated by both (Solver::set_owned_nodes), so x takes no part
/// in the cuts.
template <class S>
Partition rcb_across_rows(const S& s, int parts) {
  const auto& fam = s.families();
  const std::size_t n = s.num_nodes();
  std::vector<double> x0(n, 0.0), y(n), z(n), w(n);
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = double(s.state().X.y[i]);
    z[i] = double(s.state().X.z[i]);
    w[i] = double(std::max<offset_t>(1, fam.offsets[i + 1] - fam.offsets[i]));
  }
  return rcb(x0, y, z, w, parts);
}

namespace detail {

/// The nodes [first, last) of group g of `rows` (Solver::node_rows(): a
/// whole lattice row; node g alone when `rows` is empty).
inline std::array<std::size_t, 2> group_range(std::span<const index_t> rows, std::size_t g) {
  if (rows.empty()) return {g, g + 1};
  return {std::size_t(rows[g]), std::size_t(rows[g + 1])};
}
/// The number of groups of `rows` among n nodes (group_range).
inline std::size_t group_count(std::span<const index_t> rows, std::size_t n) {
  return rows.empty() ? n : rows.size() - 1;
}

/// Group g of `s.node_rows()` (detail::group_range): the mean of its
/// nodes' current positions X + u [m] and the sum of their work `w`, as
/// x, y, z, work.
template <class S>
std::array<double, 4> group_centre(const S& s, std::span<const double> w, std::size_t g) {
  const auto [a, b] = group_range(s.node_rows(), g);
  const auto& st = s.state();
  std::array<double, 4> c{0.0, 0.0, 0.0, 0.0};
  for (std::size_t i = a; i < b; ++i) {
    c[0] += double(st.X.x[i]) + double(st.u.x[i]);
    c[1] += double(st.X.y[i]) + double(st.u.y[i]);
    c[2] += double(st.X.z[i]) + double(st.u.z[i]);
    c[3] += w[i];
  }
  const double k = double(b - a);
  c[0] /= k, c[1] /= k, c[2] /= k;
  return c;
}

/// A partition of the groups of `rows` (node_rows(); empty: one node a
/// group) made one of the n nodes: each node gets its group's part.
inline void groups_to_nodes(std::span<const index_t> rows, std::size_t n, Partition& p) {
  if (rows.empty()) return;
  std::vector<int> owner(n);
  for (std::size_t g = 0; g + 1 < rows.size(); ++g)
    for (index_t i = rows[g]; i < rows[g + 1]; ++i) owner[std::size_t(i)] = p.owner[g];
  p.owner = std::move(owner);
}

}  // namespace detail

/// The weight fraction at each end that rcb_live's choice of the axes
/// ignores. In crushable_stack on 2 ranks, the whole box of the rows'
/// centres (debris 0.2-0.6 m out to the sides of a 0.15 m tall stack)
/// turned the cut from across the stack to along it, at 3-7 times the
/// ghosts (docs/scaling.md, "Session 21").
inline constexpr double rcb_live_trim = 0.05;

/// The bisection of a running distributed run (parallel::Balancer): the
/// node groups of `s.node_rows()` (whole lattice rows, which a rank must
/// keep whole; single nodes off the lattice), each at the mean of its
/// nodes' current positions X + u and weighted by its live work
/// (detail::live_work): per node 1 + the bonds the loop evaluates (every
/// bond on the lattice; off it, none once all are broken) +
/// `contact_weight` times its touching contacts (the pairs of which it
/// is the first node, and its wall contacts).
/// Each split's axis is the longest side of the box that holds the
/// central 90 % of the groups' work (rcb with trim = rcb_live_trim).
/// Every rank must hold the whole state (Solver::gather_state()) so that
/// all cut alike. `owner` is per node; `weight`, `lo` and `hi` are the
/// parts' work and the boxes of their groups' centroids.
/// (With each node's work `w` given: detail::live_work; the overload
/// below computes it.)
template <class S>
Partition rcb_live(const S& s, int parts, std::span<const double> w) {
  const std::size_t n = s.num_nodes();
  if (w.size() != n)
    throw InvalidArgument("parallel::rcb_live work", std::to_string(w.size()),
                          "needs one weight per node (" + std::to_string(n) + ")");
  const auto rows = s.node_rows();
  const std::size_t groups = detail::group_count(rows, n);
  std::vector<double> gx(groups), gy(groups), gz(groups), gw(groups);
  for (std::size_t g = 0; g < groups; ++g) {
    const auto c = detail::group_centre(s, w, g);
    gx[g] = c[0], gy[g] = c[1], gz[g] = c[2], gw[g] = c[3];
  }
  Partition p = rcb(gx, gy, gz, gw, parts, rcb_live_trim);
  detail::groups_to_nodes(rows, n, p);
  return p;
}

/// The same with the live work of detail::live_work(s, contact_weight).
template <class S>
Partition rcb_live(const S& s, int parts, double contact_weight) {
  if (!(std::isfinite(contact_weight) && contact_weight >= 0.0))
    throw InvalidArgument("parallel::rcb_live contact_weight", std::to_string(contact_weight), "must be finite and >= 0");
  return rcb_live(s, parts, std::span<const double>(detail::live_work(s, contact_weight)));
}

}  // namespace pdem::parallel
