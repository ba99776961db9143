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

#include <pdem/types.hpp>

#include <concepts>
#include <cstddef>
#include <vector>

namespace pdem::observe {

/// Translational kinetic energy sum_i m_i |v_i|^2 / 2 [J], summed in node
/// order (the same value for any thread count).
template <class S>
double kinetic_energy(const S& s) {
  const auto& st = s.state();
  double e = 0.0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double vx = st.v.x[i], vy = st.v.y[i], vz = st.v.z[i];
    e += 0.5 * double(st.mass[i]) * (vx * vx + vy * vy + vz * vz);
  }
  return e;
}

/// Broken directed bonds of the nodes [first, first + count) [-] (each
/// broken bond i-j counts once at i and once at j).
template <class S>
long long broken_bonds(const S& s, std::size_t first, std::size_t count) {
  using Law = typename S::law_type;
  const auto& off = s.families().offsets;
  const auto& hist = s.bond_history();
  long long n = 0;
  const auto k0 = std::size_t(off[first]), k1 = std::size_t(off[first + count]);
#pragma omp parallel for reduction(+ : n) schedule(static)
  for (std::size_t k = k0; k < k1; ++k) n += Law::is_broken(hist[k]) ? 1 : 0;
  return n;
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
  long long n = 0;
#pragma omp parallel for reduction(+ : n) schedule(static)
  for (std::size_t q = 0; q < nodes.size(); ++q) {
    const auto i = std::size_t(nodes[q]);
    for (auto k = off[i]; k < off[i + 1]; ++k) n += Law::is_broken(hist[std::size_t(k)]) ? 1 : 0;
  }
  return n;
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

/// Mean bond damage of each node's family, sum_j d_ij / n_i [-], for a
/// bond law whose history is the bond damage d (BilinearSoftening,
/// docs/model.md): it shows the softening process zone before any bond
/// breaks, which the damage index phi (Solver::damage(), broken bonds
/// only) cannot.
template <class S>
  requires std::floating_point<typename S::history_type>
std::vector<double> mean_bond_damage(const S& s) {
  const auto& off = s.families().offsets;
  const auto& hist = s.bond_history();
  std::vector<double> d(s.num_nodes(), 0.0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    double a = 0.0;
    for (auto k = off[i]; k < off[i + 1]; ++k) a += double(hist[std::size_t(k)]);
    const auto n = off[i + 1] - off[i];
    d[i] = n > 0 ? a / double(n) : 0.0;
  }
  return d;
}

}  // namespace pdem::observe
