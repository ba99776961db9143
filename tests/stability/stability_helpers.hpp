#pragma once
// Shared scaffolding of the stability tests: small lattice bodies, a
// reproducible random velocity field and the total mechanical energy.

#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pdem::test {

// The stability tests run on one OpenMP thread (ThreadCount one_thread(1),
// tests/thread_count.hpp): they use bodies of 2 to 3000 nodes, where a
// fork-join per node loop costs more than the loop; on a shared,
// oversubscribed machine spinning team threads made a 6 s test take
// minutes. Thread-count independence is tested elsewhere (ADR,
// checkpoints, contact).

/// A body made of the lattice points p + h (a, b, c) for the given integer
/// offsets (so a handful of nodes can share one body and be bonded). The
/// lattice of a shape is anchored at the centre of its box and cell-centred
/// (an odd number of spacings puts a node on the centre): the box
/// [p - (K + 1/2) h, p + (K + 1/2) h] puts the nodes on p + k h.
inline int add_lattice_points(Scene& s, const Vec3d& p, std::vector<std::array<int, 3>> offsets, const Material& m,
                              std::string name = {}) {
  const double h = s.h();
  int K = 1;
  for (const auto& o : offsets)
    for (int c : o) K = std::max(K, std::abs(c) + 1);
  auto near = [p, h, offsets](const Vec3d& x) {
    for (const auto& o : offsets)
      if ((x - p - h * Vec3d(o[0], o[1], o[2])).norm() < 0.25 * h) return true;
    return false;
  };
  return s.add_body(PredicateShape(near, Aabb{p - Vec3d::Constant((K + 0.5) * h), p + Vec3d::Constant((K + 0.5) * h)}), m,
                    std::move(name));
}

/// Deterministic uniform numbers in [-1/2, 1/2) (64-bit LCG, Knuth's MMIX).
struct Lcg {
  std::uint64_t x = 42;
  double operator()() {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(x >> 11) / double(1ULL << 53) - 0.5;
  }
};

/// Random velocities of amplitude `v` [m/s] on every node, drawn in node
/// order (every mode of the body is excited).
template <class S>
void random_velocity(S& s, double v, std::uint64_t seed = 42) {
  Lcg r{seed};
  s.set_velocity([&](const Vec3d&) -> Vec3d {
    const double a = r(), b = r(), c = r();
    return v * Vec3d(a, b, c);
  });
}

/// Kinetic + recoverable bond energy [J].
template <class S>
double mechanical_energy(const S& s) {
  const Diagnostics d = s.diagnostics();
  return d.kinetic + d.elastic;
}

/// True when every displacement and velocity is finite.
template <class S>
bool all_finite(const S& s) {
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    if (!s.state().u.get(i).allFinite() || !s.state().v.get(i).allFinite()) return false;
  return true;
}

/// Energy record of a run: bounds and the means of its first and last tenth.
struct EnergyRecord {
  double e0 = 0, emin = 1e300, emax = 0, early = 0, late = 0;
  /// Largest relative deviation from the initial energy.
  double spread() const { return std::max(emax / e0 - 1.0, 1.0 - emin / e0); }
  /// Relative change of the mean energy between the first and last tenth.
  double drift() const { return late / early - 1.0; }
};

/// Runs `chunks` x `every` steps, recording the energy after each chunk.
template <class S>
EnergyRecord record_energy(S& s, int chunks, int every) {
  EnergyRecord r;
  r.e0 = mechanical_energy(s);
  const int tenth = std::max(1, chunks / 10);
  for (int k = 1; k <= chunks; ++k) {
    s.run(every);
    const double e = mechanical_energy(s);
    r.emin = std::min(r.emin, e);
    r.emax = std::max(r.emax, e);
    if (k <= tenth) r.early += e / tenth;
    if (k > chunks - tenth) r.late += e / tenth;
  }
  return r;
}

}  // namespace pdem::test
