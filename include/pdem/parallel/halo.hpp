#pragma once
/// The halo of a decomposition: which nodes a part needs from the others to
/// evaluate the full family rows of the nodes it owns (bond ghosts), and
/// which nodes lie within a distance of its box (contact ghosts: the
/// contact cutoff plus the Verlet skin), with the matching send lists.
/// Computed from global data (the families, every node's owner and
/// position) by every part alike, so the parts agree on it without
/// communicating; every list is in ascending global node id, so a part's
/// ghosts arrive in one order whatever the decomposition.
///
/// @code
/// const auto part = pdem::parallel::rcb(x, y, z, w, ranks);
/// const auto halo = pdem::parallel::bond_halo(s.families(), part.owner, ranks);
/// // halo.ghosts[r]: what rank r receives each step; halo.send[r][q]: what r sends to q
/// @endcode

#include <pdem/errors.hpp>
#include <pdem/parallel/rcb.hpp>
#include <pdem/search/families.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace pdem::parallel {

/// Ghosts and send lists of every part.
struct HaloPlan {
  /// ghosts[r]: the nodes part r needs and does not own, ascending.
  std::vector<std::vector<index_t>> ghosts;
  /// send[r][q]: the nodes part r owns that part q needs, ascending (the
  /// transpose of ghosts: send[r][q] = {g in ghosts[q] : owner[g] = r}).
  std::vector<std::vector<std::vector<index_t>>> send;
  /// Nodes exchanged per refresh, over every part.
  std::size_t total_ghosts() const {
    std::size_t n = 0;
    for (const auto& g : ghosts) n += g.size();
    return n;
  }
};

namespace detail {

inline void check_owner(std::span<const int> owner, std::size_t n, int parts, const std::string& who) {
  if (owner.size() != n)
    throw InvalidArgument(who + " owner", std::to_string(owner.size()) + " entries",
                          "needs one rank per node (" + std::to_string(n) + ")");
  if (parts < 1) throw InvalidArgument(who + " parts", std::to_string(parts), "must be >= 1");
  for (std::size_t i = 0; i < n; ++i)
    if (owner[i] < 0 || owner[i] >= parts)
      throw InvalidArgument(who + " owner[" + std::to_string(i) + "]", std::to_string(owner[i]),
                            "must be a rank in [0, " + std::to_string(parts) + ")");
}

// Sends from ghosts: send[r][q] lists q's ghosts that r owns (ascending,
// because ghosts[q] is).
inline void fill_send(HaloPlan& h, std::span<const int> owner, int parts) {
  h.send.assign(std::size_t(parts), std::vector<std::vector<index_t>>(std::size_t(parts)));
  for (int q = 0; q < parts; ++q)
    for (index_t g : h.ghosts[std::size_t(q)]) h.send[std::size_t(owner[std::size_t(g)])][std::size_t(q)].push_back(g);
}

}  // namespace detail

/// Bond ghosts: for each part, the neighbours of its nodes that other
/// parts own (every node a full family row of its own nodes reads).
inline HaloPlan bond_halo(const Families& fam, std::span<const int> owner, int parts) {
  const std::size_t n = fam.num_nodes();
  detail::check_owner(owner, n, parts, "parallel::bond_halo");
  HaloPlan h;
  h.ghosts.assign(std::size_t(parts), {});
  // Every bond across a part boundary names a ghost of the row's part;
  // sorted and made unique per part (memory: the boundary bonds, not parts x nodes).
  for (std::size_t i = 0; i < n; ++i) {
    const int r = owner[i];
    for (index_t j : fam.row(i))
      if (owner[std::size_t(j)] != r) h.ghosts[std::size_t(r)].push_back(j);
  }
  for (auto& g : h.ghosts) {
    std::sort(g.begin(), g.end());
    g.erase(std::unique(g.begin(), g.end()), g.end());
  }
  detail::fill_send(h, owner, parts);
  return h;
}

/// Contact ghosts: for each part, the nodes of other parts within
/// `reach` [m] of its box (lo, hi of its own nodes; a node within reach of
/// the box may touch one of its nodes: reach = the largest contact distance,
/// 2 r_max, plus the Verlet skin). Cost: nodes x parts box tests.
inline HaloPlan contact_halo(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                             const Partition& part, double reach) {
  const std::size_t n = x.size();
  const int parts = part.parts();
  detail::check_owner(part.owner, n, parts, "parallel::contact_halo");
  if (y.size() != n || z.size() != n)
    throw InvalidArgument("parallel::contact_halo sizes", std::to_string(y.size()) + ", " + std::to_string(z.size()),
                          "x, y and z need one entry per node (" + std::to_string(n) + ")");
  if (!(std::isfinite(reach) && reach >= 0.0))
    throw InvalidArgument("parallel::contact_halo reach", std::to_string(reach), "must be finite and >= 0");
  HaloPlan h;
  h.ghosts.assign(std::size_t(parts), {});
  for (std::size_t i = 0; i < n; ++i) {
    const double p[3] = {x[i], y[i], z[i]};
    for (int r = 0; r < parts; ++r) {
      if (part.owner[i] == r) continue;
      const auto& lo = part.lo[std::size_t(r)];
      const auto& hi = part.hi[std::size_t(r)];
      double d2 = 0.0;  // squared distance from the box
      for (int c = 0; c < 3; ++c) {
        const double d = p[c] < lo[std::size_t(c)] ? lo[std::size_t(c)] - p[c]
                                                   : p[c] > hi[std::size_t(c)] ? p[c] - hi[std::size_t(c)] : 0.0;
        d2 += d * d;
      }
      if (d2 <= reach * reach) h.ghosts[std::size_t(r)].push_back(index_t(i));
    }
  }
  detail::fill_send(h, part.owner, parts);
  return h;
}

}  // namespace pdem::parallel
