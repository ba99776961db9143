#pragma once
/// Cheap observables of a solver's state that a driver records every few
/// steps: translational kinetic energy, broken and total directed bonds of
/// a node range or node list, and the mean bond damage of each node's
/// family. None of them runs the bond law (Solver::diagnostics() does,
/// for the energies); each is a plain loop over the state or the bond
/// history.
///
/// `S` is a pdem::Solver (anything with state(), families(),
/// bond_history() and a `law_type` with `is_broken(history)`).
///
/// In a distributed run (Solver::distribute) the sums and counts are the
/// run's, collective: each rank counts its own nodes and the ranks' counts
/// are added (exactly: kinetic_energy is a parallel::ExactSum, in the
/// serial run too), so every rank gets the serial run's value.

#include <pdem/detail/parallel.hpp>
#include <pdem/parallel/communicator.hpp>
#include <pdem/types.hpp>

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace pdem::observe {

namespace detail {
// The communicator of a distributed run (null: serial), and whether node i
// is this rank's.
template <class S>
parallel::Communicator* comm_of(const S& s) {
  if constexpr (requires { s.communicator(); }) return s.communicator();
  else return nullptr;
}
template <class S>
auto mine(const S& s) {
  const std::uint8_t* own = nullptr;
  if constexpr (requires { s.owned_nodes(); })
    if (comm_of(s) && !s.owned_nodes().empty()) own = s.owned_nodes().data();
  return [own](std::size_t i) { return !own || own[i] != 0; };
}
// The nodes mine(s) takes, as ranges [spans[2k], spans[2k + 1]) in
// ascending order (NodeState::spans); empty: every node.
template <class S>
const std::vector<index_t>& own_spans(const S& s) {
  static const std::vector<index_t> every;
  if constexpr (requires { s.owned_nodes(); })
    if (comm_of(s) && !s.owned_nodes().empty()) return s.state().spans;
  return every;
}
// The sum over the ranks of `n` (n itself in a serial run).
inline long long over_ranks(long long n, parallel::Communicator* c) {
  if (!c) return n;
  std::int64_t v[1] = {std::int64_t(n)};
  c->allreduce_sum(v);
  return (long long)v[0];
}
}  // namespace detail

/// Translational kinetic energy sum_i m_i |v_i|^2 / 2 [J]: each node's
/// term in double, summed exactly over the nodes (the same value for any
/// thread count, and on any number of ranks).
template <class S>
double kinetic_energy(const S& s) {
  const auto& st = s.state();
  auto e = pdem::detail::exact_sums_in<1>(st.size(), detail::own_spans(s), [&](std::size_t i, std::array<double, 1>& acc) {
    const double vx = st.v.x[i], vy = st.v.y[i], vz = st.v.z[i];
    acc[0] = 0.5 * double(st.mass[i]) * (vx * vx + vy * vy + vz * vz);
  });
  return pdem::detail::reduce_exact(e, detail::comm_of(s))[0];
}

/// The sum of f(i) over the listed nodes (f's unit): each term in double,
/// summed exactly (parallel::ExactSum), so the same bits for any thread
/// count, any order of the list and, in a distributed run, any number of
/// ranks (each adds the listed nodes it owns; collective).
template <class S, class F>
double sum_over(const S& s, const std::vector<index_t>& nodes, F&& f) {
  const auto own = detail::mine(s);
  auto e = pdem::detail::exact_sums<1>(
      nodes.size(), [&](std::size_t q) { return own(std::size_t(nodes[q])); },
      [&](std::size_t q, std::array<double, 1>& acc) { acc[0] = double(f(std::size_t(nodes[q]))); });
  return pdem::detail::reduce_exact(e, detail::comm_of(s))[0];
}

/// Broken directed bonds of the nodes [first, first + count) [-] (each
/// broken bond i-j counts once at i and once at j).
template <class S>
long long broken_bonds(const S& s, std::size_t first, std::size_t count) {
  using Law = typename S::law_type;
  const auto& off = s.families().offsets;
  const auto& hist = s.bond_history();
  const auto own = detail::mine(s);
  long long n = 0;
#pragma omp parallel for reduction(+ : n) schedule(static)
  for (std::size_t i = first; i < first + count; ++i) {
    if (!own(i)) continue;
    for (auto k = off[i]; k < off[i + 1]; ++k) n += Law::is_broken(hist[std::size_t(k)]) ? 1 : 0;
  }
  return detail::over_ranks(n, detail::comm_of(s));
}

/// Broken directed bonds of every node [-].
template <class S>
long long broken_bonds(const S& s) {
  return broken_bonds(s, 0, s.num_nodes());
}

/// Broken directed bonds of the listed nodes [-].
template <class S>
long long broken_bonds_of(const S& s, const std::vector<index_t>& nodes) {
  using Law = typename S::law_type;
  const auto& off = s.families().offsets;
  const auto& hist = s.bond_history();
  const auto own = detail::mine(s);
  long long n = 0;
#pragma omp parallel for reduction(+ : n) schedule(static)
  for (std::size_t q = 0; q < nodes.size(); ++q) {
    const auto i = std::size_t(nodes[q]);
    if (!own(i)) continue;
    for (auto k = off[i]; k < off[i + 1]; ++k) n += Law::is_broken(hist[std::size_t(k)]) ? 1 : 0;
  }
  return detail::over_ranks(n, detail::comm_of(s));
}

/// Directed bonds of the nodes [first, first + count) [-].
template <class S>
long long bond_count(const S& s, std::size_t first, std::size_t count) {
  const auto& off = s.families().offsets;
  return (long long)(off[first + count] - off[first]);
}

/// Directed bonds of the listed nodes [-].
template <class S>
long long bond_count_of(const S& s, const std::vector<index_t>& nodes) {
  const auto& off = s.families().offsets;
  long long n = 0;
  for (index_t i : nodes) n += (long long)(off[std::size_t(i) + 1] - off[std::size_t(i)]);
  return n;
}

namespace detail {
template <class S>
double mean_bond_damage_of(const S& s, std::size_t i) {
  const auto& off = s.families().offsets;
  const auto& hist = s.bond_history();
  double a = 0.0;
  for (auto k = off[i]; k < off[i + 1]; ++k) a += double(hist[std::size_t(k)]);
  const auto n = off[i + 1] - off[i];
  return n > 0 ? a / double(n) : 0.0;
}
}  // namespace detail

/// Mean bond damage of each node's family, sum_j d_ij / n_i [-], for a
/// bond law whose history is the bond damage d (BilinearSoftening,
/// docs/model.md): it shows the softening process zone before any bond
/// breaks, which the damage index phi (Solver::damage(), broken bonds
/// only) cannot.
template <class S>
  requires std::floating_point<typename S::history_type>
std::vector<double> mean_bond_damage(const S& s) {
  std::vector<double> d(s.num_nodes(), 0.0);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = detail::mean_bond_damage_of(s, i);
  return d;
}
/// The same of the listed nodes, in their order (e.g. a rank's own nodes:
/// io::collect_section).
template <class S, class I>
  requires std::floating_point<typename S::history_type> && std::integral<I>
std::vector<double> mean_bond_damage(const S& s, std::span<const I> nodes) {
  std::vector<double> d(nodes.size(), 0.0);
  for (std::size_t q = 0; q < nodes.size(); ++q) d[q] = detail::mean_bond_damage_of(s, std::size_t(nodes[q]));
  return d;
}

}  // namespace pdem::observe
