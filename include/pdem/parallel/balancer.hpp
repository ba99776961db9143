#pragma once
/// Migration and rebalancing of a distributed run (docs/scaling.md):
/// parallel::Balancer watches each rank's live work and its nodes'
/// positions, and when the load has drifted (or nodes have flown into
/// another rank's region) it cuts the run anew at the nodes' current
/// positions (the bisection of parallel::rcb_live, from each rank's own
/// rows) if that cut lowers the modelled cost of the heaviest rank, its
/// work plus its ghosts (BalanceOptions::ghost_weight), and, if the cut
/// moves a node, moves the run there (Solver::gather_state +
/// Solver::distribute). The run goes on bitwise as it would have, on any
/// number of ranks.
///
/// @code
/// pdem::parallel::Balancer balance({.max_imbalance = 1.2, .escape = 2 * h});
/// for (long k = 0; k < steps; ++k) {
///   s.step();
///   if (k % 100 == 0) balance.check(s);   // collective: every rank, same step
/// }
/// @endcode

#include <pdem/errors.hpp>
#include <pdem/parallel/communicator.hpp>
#include <pdem/parallel/rcb.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace pdem::parallel {

struct BalanceOptions {
  /// Rebalance when the heaviest rank's work exceeds this times the mean
  /// and the imbalance has grown by 5 % since the last cut (a cut along
  /// whole lattice rows cannot always reach 1).
  double max_imbalance = 1.2;
  /// [m] > 0: also rebalance when more nodes than right after the last
  /// cut lie deeper than this inside the box of another rank's nodes
  /// (their current positions, each side moved in by `escape`): fragments
  /// that flew into another rank's region, whose contacts that rank would
  /// otherwise read as ghosts. A part that moves or deforms as a whole, and
  /// debris that flies off into free space, do not trigger. 0: positions
  /// never trigger.
  double escape = 0.0;
  /// Work of one touching contact, in bond updates (rcb_live). The
  /// default is the kernels' cost ratio on one Zen 3 core, rounded down
  /// (docs/performance.md): the DEM packing evaluates 2.7e7 touching pairs/s
  /// (4.8e6 particle-steps/s, 5.6 pairs a sphere), the bond loop 2.8e8 to
  /// 4e8 bond updates/s.
  double contact_weight = 10.0;
  /// Cost of one ghost a step, in bond updates: a node a rank receives for
  /// its bond rows, or a touching contact between two ranks' nodes (each
  /// rank counts one). > 0: a cut that a trigger calls for is made only if
  /// it lowers the heaviest rank's modelled cost, work + ghost_weight x
  /// ghosts, by more than 5 %; otherwise the check declines it and takes
  /// the present state as its new baseline. 0: every triggered cut is made.
  /// The default is an order of magnitude from a measurement
  /// (docs/scaling.md, "Session 22"): crushable_stack's cuts on 2 ranks
  /// (Zen 5) cost 0.28 ms a step for 4,000-5,000 more ghosts a rank,
  /// 55-70 ns a ghost, about 20 bond updates at the loop's 3 ns; DC's rows
  /// dealt in turn (pdem_mpi_step --stripes) price a bond ghost at 8-30.
  double ghost_weight = 20.0;
};

/// What a Balancer check saw and did (the same on every rank).
struct BalanceReport {
  bool moved = false;          ///< the run was cut anew
  double imbalance = 1.0;      ///< heaviest rank's work over the mean, before
  double imbalance_after = 1.0;  ///< the same after the new cut (= imbalance when not moved)
  long long escaped = 0;       ///< nodes deeper than `escape` inside another rank's box (0: not measured)
  long long escaped_at_cut = 0;  ///< the same right after the last cut (the baseline of `by_escape`)
  bool by_escape = false;      ///< the escape trigger fired (escaped > escaped_at_cut)
  bool by_drift = false;       ///< the load trigger fired (imbalance above max_imbalance and 5 % above the last cut's)
  bool declined = false;       ///< a trigger fired, but the cut would not have paid (ghost_weight)
  /// Heaviest rank's modelled cost (work + ghost_weight x ghosts) over the
  /// mean work, now and with the new cut (0: not evaluated; with
  /// ghost_weight > 0, when a trigger fired).
  double cost = 0.0, cost_after = 0.0;
  long long nodes_moved = 0;   ///< nodes that changed rank
};

class Balancer {
 public:
  explicit Balancer(BalanceOptions o = {}) : m_o(o) {
    if (!(std::isfinite(o.max_imbalance) && o.max_imbalance >= 1.0))
      throw InvalidArgument("BalanceOptions::max_imbalance", std::to_string(o.max_imbalance), "must be finite and >= 1");
    if (!(std::isfinite(o.escape) && o.escape >= 0.0))
      throw InvalidArgument("BalanceOptions::escape", std::to_string(o.escape), "must be finite and >= 0 [m]");
    if (!(std::isfinite(o.contact_weight) && o.contact_weight >= 0.0))
      throw InvalidArgument("BalanceOptions::contact_weight", std::to_string(o.contact_weight),
                            "must be finite and >= 0");
    if (!(std::isfinite(o.ghost_weight) && o.ghost_weight >= 0.0))
      throw InvalidArgument("BalanceOptions::ghost_weight", std::to_string(o.ghost_weight), "must be finite and >= 0");
  }

  /// Measures the ranks' work and (with `escape`) their nodes' positions,
  /// and cuts the run anew when either says so and (with ghost_weight) the
  /// cut pays (collective: every rank of a distributed run, at the same
  /// step). Cost without a trigger: one pass over every node's intact
  /// count, this rank's nodes and the contact rows, one gather of a number
  /// and of a box per rank and one integer reduction. A trigger adds the
  /// cut (a gather of 4 numbers a row) and the ghost counts of both
  /// decompositions (this rank's bond rows and touching contacts, one
  /// reduction of a number a rank each). The first check only records the
  /// ranks' imbalance and escaped nodes.
  template <class S>
  BalanceReport check(S& s) {
    Communicator& comm = need_comm(s, "check");
    BalanceReport r;
    const std::vector<double> w = detail::live_work(s, m_o.contact_weight);
    const std::vector<double> work = rank_work(s, comm, w);
    r.imbalance = r.imbalance_after = max_over_mean(work);
    if (!m_recorded) {
      record(s, comm, r.imbalance);
      r.escaped = r.escaped_at_cut = m_escaped;
      return r;
    }
    r.escaped_at_cut = m_escaped;
    if (m_o.escape > 0.0) r.escaped = escaped(s, comm);
    r.by_escape = r.escaped > m_escaped;
    r.by_drift = r.imbalance > m_o.max_imbalance && r.imbalance > 1.05 * m_base;
    if (!r.by_escape && !r.by_drift) {
      // A part that deformed without a cut: the baseline follows it down,
      // never up (only new escapes trigger).
      m_escaped = std::min(m_escaped, r.escaped);
      return r;
    }
    const Partition p = cut(s, comm, w);
    if (m_o.ghost_weight > 0.0) {
      r.cost = modelled_cost(s, comm, s.node_owner(), work);
      r.cost_after = modelled_cost(s, comm, p.owner, p.weight);
      if (!(r.cost_after < 0.95 * r.cost)) {
        // Not worth its ghosts: the present state is the new baseline, so
        // that only a further drift or new escapes ask again.
        r.declined = true;
        m_base = r.imbalance;
        m_escaped = r.escaped;
        return r;
      }
    }
    move_to(s, comm, p, r);
    return r;
  }

  /// Cuts the run anew at the current positions and live work (collective),
  /// and moves it there if the cut moves a node, whatever it costs. The
  /// cut is parallel::rcb_live's, made from each rank's own lattice rows
  /// (or nodes): their mean positions and live work, 4 numbers a row,
  /// gathered. Cost: that gather and the bisection; when nodes move, one
  /// gather of the whole state (Solver::gather_state) and the new halo
  /// plans.
  template <class S>
  BalanceReport rebalance(S& s) {
    Communicator& comm = need_comm(s, "rebalance");
    BalanceReport r;
    const std::vector<double> w = detail::live_work(s, m_o.contact_weight);
    r.imbalance = max_over_mean(rank_work(s, comm, w));
    move_to(s, comm, cut(s, comm, w), r);
    r.escaped = r.escaped_at_cut = m_escaped;
    return r;
  }

  const BalanceOptions& options() const noexcept { return m_o; }

 private:
  template <class S>
  static Communicator& need_comm(const S& s, const char* who) {
    if (!s.communicator())
      throw InvalidArgument(std::string("Balancer::") + who, "a serial run",
                            "needs a distributed solver (Solver::distribute first)");
    return *s.communicator();
  }

  // The run moved to the cut p (if p moves a node), and the baselines
  // recorded there.
  template <class S>
  void move_to(S& s, Communicator& comm, const Partition& p, BalanceReport& r) {
    const auto old = s.node_owner();
    for (std::size_t i = 0; i < p.owner.size(); ++i) r.nodes_moved += p.owner[i] != old[i] ? 1 : 0;
    r.imbalance_after = p.imbalance();
    r.moved = r.nodes_moved > 0;
    if (r.moved) {
      s.gather_state(true);
      s.distribute(p.owner, comm);
    }
    record(s, comm, r.imbalance_after);
  }

  // parallel::rcb_live(s, P, w) without the whole state: each rank
  // computes its own groups' (lattice rows', else nodes') centres and
  // work, where they are current, with rcb_live's detail::group_centre,
  // and one allgather gives every rank all of them.
  template <class S>
  static Partition cut(const S& s, Communicator& comm, const std::vector<double>& w) {
    const std::size_t n = s.num_nodes();
    const auto rows = s.node_rows();
    const auto owner = s.node_owner();
    const std::size_t groups = detail::group_count(rows, n);
    auto rank_of = [&](std::size_t g) { return owner[detail::group_range(rows, g)[0]]; };
    std::vector<double> mine;
    for (std::size_t g = 0; g < groups; ++g)
      if (rank_of(g) == comm.rank()) {
        const auto c = detail::group_centre(s, std::span<const double>(w), g);
        mine.insert(mine.end(), c.begin(), c.end());
      }
    std::vector<double> all;
    std::vector<int> counts;
    comm.allgather(mine, all, counts);
    std::vector<std::size_t> at(counts.size(), 0);
    for (std::size_t q = 1; q < counts.size(); ++q) at[q] = at[q - 1] + std::size_t(counts[q - 1]);
    std::vector<double> x(groups), y(groups), z(groups), gw(groups);
    for (std::size_t g = 0; g < groups; ++g) {
      std::size_t& c = at[std::size_t(rank_of(g))];
      x[g] = all[c], y[g] = all[c + 1], z[g] = all[c + 2], gw[g] = all[c + 3];
      c += 4;
    }
    Partition p = rcb(x, y, z, gw, comm.size(), rcb_live_trim);
    detail::groups_to_nodes(rows, n, p);
    return p;
  }

  // Each rank's work from its own nodes (where it is current), gathered:
  // every rank computes the same values from the same numbers.
  template <class S>
  static std::vector<double> rank_work(const S& s, Communicator& comm, const std::vector<double>& w) {
    const auto owner = s.node_owner();
    const int me = comm.rank();
    double mine = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i)
      if (owner[i] == me) mine += w[i];
    std::vector<double> all;
    std::vector<int> counts;
    comm.allgather(std::span<const double>(&mine, 1), all, counts);
    return all;
  }

  // The heaviest rank's work + ghost_weight x ghosts over the mean work,
  // were the run cut by `owner` (the ranks' work under it: `work`). A
  // rank's ghosts: the other ranks' bond neighbours of its nodes (as
  // parallel::bond_halo counts them), and its touching contacts with
  // another rank's nodes. Each rank counts the bond ghosts of the rows
  // `owner` gives it (the families are every rank's), and the touching
  // contacts of the rows it holds now (where they are current); one
  // integer reduction of a number a rank.
  template <class S>
  double modelled_cost(const S& s, Communicator& comm, std::span<const int> owner, std::span<const double> work) const {
    const std::size_t n = s.num_nodes(), P = std::size_t(comm.size());
    const int me = comm.rank();
    const auto now = s.node_owner();
    const auto& fam = s.families();
    std::vector<std::int64_t> ghosts(P, 0);
    std::vector<std::uint8_t> seen(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (owner[i] == me)
        for (index_t j : fam.row(i))
          if (owner[std::size_t(j)] != me && !seen[std::size_t(j)]) seen[std::size_t(j)] = 1, ++ghosts[std::size_t(me)];
    for (std::size_t row = 0; row < s.num_contact_rows(); ++row) {
      if (now[s.contact_row_key(row) % n] != me) continue;
      s.visit_contact_row(row, [&](const auto&, auto, auto, const auto&, const auto&, const auto&, const auto&,
                                   index_t i, index_t j) {
        if (j < 0) return;  // a wall
        const int a = owner[std::size_t(i)], b = owner[std::size_t(j)];
        if (a != b) ++ghosts[std::size_t(a)], ++ghosts[std::size_t(b)];
      });
    }
    comm.allreduce_sum(std::span<std::int64_t>(ghosts));
    double total = 0.0, worst = 0.0;
    for (std::size_t q = 0; q < P; ++q) {
      total += work[q];
      worst = std::max(worst, work[q] + m_o.ghost_weight * double(ghosts[q]));
    }
    return total > 0.0 ? worst * double(P) / total : 1.0;
  }

  template <class S>
  void record(const S& s, Communicator& comm, double imb) {
    m_recorded = true;
    m_base = imb;
    m_escaped = m_o.escape > 0.0 ? escaped(s, comm) : 0;
  }

  // Nodes of every rank deeper than `escape` inside another rank's box
  // (the boxes of the ranks' nodes now; one gather of 6 numbers a rank,
  // one integer reduction). Each rank tests its nodes against the boxes
  // that reach its own only.
  template <class S>
  long long escaped(const S& s, Communicator& comm) const {
    const double inf = std::numeric_limits<double>::infinity();
    std::array<double, 6> box{inf, inf, inf, -inf, -inf, -inf};  // lo x, y, z, hi x, y, z [m]
    for_own(s, [&](const std::array<double, 3>& x) {
      for (std::size_t c = 0; c < 3; ++c) box[c] = std::min(box[c], x[c]), box[c + 3] = std::max(box[c + 3], x[c]);
    });
    std::vector<double> all;
    std::vector<int> counts;
    comm.allgather(box, all, counts);
    const double e = m_o.escape;
    std::vector<std::array<double, 6>> near;  // the others' boxes moved in by e, where they overlap this rank's
    for (int q = 0; q < comm.size(); ++q) {
      if (q == comm.rank() || counts[std::size_t(q)] != 6) continue;
      std::array<double, 6> b;
      bool reach = true;
      for (std::size_t c = 0; c < 3; ++c) {
        b[c] = all[6 * std::size_t(q) + c] + e;
        b[c + 3] = all[6 * std::size_t(q) + c + 3] - e;
        reach = reach && b[c] < b[c + 3] && b[c] < box[c + 3] && b[c + 3] > box[c];
      }
      if (reach) near.push_back(b);
    }
    std::int64_t out = 0;
    if (!near.empty())
      for_own(s, [&](const std::array<double, 3>& x) {
        for (const auto& b : near)
          if (x[0] > b[0] && x[0] < b[3] && x[1] > b[1] && x[1] < b[4] && x[2] > b[2] && x[2] < b[5]) {
            ++out;
            return;
          }
      });
    comm.allreduce_sum(std::span<std::int64_t>(&out, 1));
    return (long long)out;
  }

  template <class S, class F>
  static void for_own(const S& s, F&& f) {
    const auto& st = s.state();
    const auto owner = s.node_owner();
    const int me = s.communicator()->rank();
    for (std::size_t i = 0; i < owner.size(); ++i)
      if (owner[i] == me)
        f(std::array<double, 3>{double(st.X.x[i]) + double(st.u.x[i]), double(st.X.y[i]) + double(st.u.y[i]),
                                double(st.X.z[i]) + double(st.u.z[i])});
  }

  BalanceOptions m_o;
  bool m_recorded = false;    // a check or cut has recorded the baseline
  double m_base = 1.0;        // the imbalance right after the last cut
  long long m_escaped = 0;     // escaped nodes right after the last cut (lowered as parts deform)
};

}  // namespace pdem::parallel
