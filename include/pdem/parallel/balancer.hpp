#pragma once
/// Migration and rebalancing of a distributed run (docs/scaling.md):
/// parallel::Balancer watches each rank's live work and its nodes'
/// positions, and when the load has drifted (or nodes have flown out of
/// their rank's region) it cuts the run anew at the nodes' current
/// positions (parallel::rcb_live) and moves it there
/// (Solver::gather_state + Solver::distribute). The run goes on bitwise
/// as it would have, on any number of ranks.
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
#include <string>
#include <vector>

namespace pdem::parallel {

struct BalanceOptions {
  /// Rebalance when the heaviest rank's work exceeds this times the mean
  /// and the imbalance has grown by 5 % since the last cut (a cut along
  /// whole lattice rows cannot always reach 1).
  double max_imbalance = 1.2;
  /// [m] > 0: also rebalance when a node lies farther than this outside
  /// the box its rank's nodes filled at the last cut (fragments that flew
  /// into another rank's region); 0: positions never trigger.
  double escape = 0.0;
  /// Work of one touching contact, in bond updates (rcb_live). The
  /// default is the kernels' cost ratio on one Zen 3 core, rounded down
  /// (docs/performance.md): the DEM packing evaluates 2.7e7 touching pairs/s
  /// (4.8e6 particle-steps/s, 5.6 pairs a sphere), the bond loop 2.8e8 to
  /// 4e8 bond updates/s.
  double contact_weight = 10.0;
};

/// What a Balancer check saw and did (the same on every rank).
struct BalanceReport {
  bool moved = false;          ///< the run was cut anew
  double imbalance = 1.0;      ///< heaviest rank's work over the mean, before
  double imbalance_after = 1.0;  ///< the same after the new cut (= imbalance when not moved)
  long long escaped = 0;       ///< nodes farther than `escape` outside their rank's box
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
  }

  /// Measures the ranks' work and (with `escape`) their nodes' positions,
  /// and cuts the run anew when either says so (collective: every rank of
  /// a distributed run, at the same step). Cost without a cut: one pass
  /// over this rank's nodes and contact rows, one gather of a number per
  /// rank and one integer reduction. The first check only records the
  /// ranks' boxes and imbalance.
  template <class S>
  BalanceReport check(S& s) {
    Communicator& comm = need_comm(s, "check");
    BalanceReport r;
    r.imbalance = r.imbalance_after = imbalance(s, comm);
    if (m_box.empty()) {
      record(s, r.imbalance);
      return r;
    }
    if (m_o.escape > 0.0) {
      std::int64_t out = escaped(s);
      comm.allreduce_sum(std::span<std::int64_t>(&out, 1));
      r.escaped = out;
    }
    if (r.escaped > 0 || (r.imbalance > m_o.max_imbalance && r.imbalance > 1.05 * m_base)) {
      const BalanceReport c = rebalance(s);
      r.moved = c.moved;
      r.imbalance_after = c.imbalance_after;
      r.nodes_moved = c.nodes_moved;
    }
    return r;
  }

  /// Cuts the run anew at the current positions and live work, and moves
  /// it there (collective). Cost: one gather of the whole state
  /// (Solver::gather_state), the bisection, and the new halo plans.
  template <class S>
  BalanceReport rebalance(S& s) {
    Communicator& comm = need_comm(s, "rebalance");
    BalanceReport r;
    s.gather_state(true);
    const std::vector<double> w = detail::live_work(s, m_o.contact_weight);
    const Partition p = rcb_live(s, comm.size(), std::span<const double>(w));
    r.imbalance = imbalance_of(w, s.node_owner(), comm.size());
    const auto old = s.node_owner();
    for (std::size_t i = 0; i < p.owner.size(); ++i) r.nodes_moved += p.owner[i] != old[i] ? 1 : 0;
    r.imbalance_after = p.imbalance();
    r.moved = r.nodes_moved > 0;
    if (r.moved) s.distribute(p.owner, comm);
    record(s, r.imbalance_after);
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

  static double imbalance_of(const std::vector<double>& w, std::span<const int> owner, int P) {
    std::vector<double> rank(std::size_t(P), 0.0);
    for (std::size_t i = 0; i < w.size(); ++i) rank[std::size_t(owner[i])] += w[i];
    return max_over_mean(rank);
  }

  // Each rank's work from its own nodes (where it is current), gathered:
  // every rank computes the same value from the same numbers.
  template <class S>
  double imbalance(const S& s, Communicator& comm) {
    const std::vector<double> w = detail::live_work(s, m_o.contact_weight);
    const auto owner = s.node_owner();
    const int me = comm.rank();
    double mine = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i)
      if (owner[i] == me) mine += w[i];
    std::vector<double> all;
    std::vector<int> counts;
    comm.allgather(std::span<const double>(&mine, 1), all, counts);
    return max_over_mean(all);
  }

  template <class S>
  void record(const S& s, double imb) {
    m_base = imb;
    m_box = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
             -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for_own(s, [&](const std::array<double, 3>& x) {
      for (int c = 0; c < 3; ++c) {
        m_box[std::size_t(c)] = std::min(m_box[std::size_t(c)], x[std::size_t(c)]);
        m_box[std::size_t(c) + 3] = std::max(m_box[std::size_t(c) + 3], x[std::size_t(c)]);
      }
    });
  }

  template <class S>
  std::int64_t escaped(const S& s) const {
    std::int64_t out = 0;
    const double e = m_o.escape;
    for_own(s, [&](const std::array<double, 3>& x) {
      bool o = false;
      for (std::size_t c = 0; c < 3; ++c) o = o || x[c] < m_box[c] - e || x[c] > m_box[c + 3] + e;
      out += o ? 1 : 0;
    });
    return out;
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
  std::vector<double> m_box;  // this rank's nodes' box at the last cut: lo x, y, z, hi x, y, z [m]
  double m_base = 1.0;        // the imbalance right after the last cut
};

}  // namespace pdem::parallel
