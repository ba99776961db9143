// Bond-force step on the DC (Brazilian) specimen at the paper's resolution
// (docs/model.md 5.1: cylinder D = 50 mm, t = 25 mm along y, h = D/64, delta = 3h:
// about 103,000 nodes and 11.7 million directed bonds), for PMB and the
// bilinear law, float and double, 1 and 2 threads; the bilinear law also on
// a disc with a band of softened bonds (BondForcesSoftened).
//
// Reports directed bond updates per second ("bond_updates/s") and the bond
// storage per directed bond ("bytes/bond"). The displacement is a small
// homogeneous stretch (1e-4), so no bond breaks and every iteration does the
// same work.
//
// A yardstick built from the same flags runs in the same iterations: the
// plainest CSR PMB loop on the same families and scalar type (positions
// x = X + u, |xi| as a float per bond, a byte per bond for the broken flag,
// no stencil, no lanes; ../shared/bench/naive_pmb_loop.cpp's loop).
// "plain_updates/s" is its rate and "x_plain" pdem's rate over it, timed
// alternately so that a change of the machine's load hits both. The label
// says how the lattice loop walks its runs (Solver::bond_blocks): "blocks"
// or "exact" (PDEM_BOND_LOOP=blocks|exact forces either).
//
//   bench_bonds --benchmark_min_time=1 --benchmark_repetitions=3

#include "bench_common.hpp"
#include <pdem/pdem.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>
#include <typeinfo>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

constexpr double kD = 0.05;        // disc diameter [m]
constexpr double kT = 0.025;       // disc thickness [m]
constexpr double kH = kD / 64.0;   // paper resolution [m]

pdem::Scene dc_scene() {
  pdem::Scene scene(kH);
  scene.add_body(pdem::Cylinder({0, 0, 0}, {0, 1, 0}, 0.5 * kD, kT), pdem::Material{}, "disc");
  return scene;
}

template <class Law>
Law make_law(const pdem::Horizon& hz);
template <>
pdem::Pmb<double> make_law(const pdem::Horizon& hz) { return pdem::Pmb<double>::from_material(4.5e6, 12.0, hz); }
template <>
pdem::Pmb<float> make_law(const pdem::Horizon& hz) { return pdem::Pmb<float>::from_material(4.5e6, 12.0, hz); }
template <>
pdem::BilinearSoftening<double> make_law(const pdem::Horizon& hz) {
  return pdem::BilinearSoftening<double>::from_material(4.5e6, 18e3, 12.0, hz, pdem::SofteningRule::paper);
}
template <>
pdem::BilinearSoftening<float> make_law(const pdem::Horizon& hz) {
  return pdem::BilinearSoftening<float>::from_material(4.5e6, 18e3, 12.0, hz, pdem::SofteningRule::paper);
}

using pdem_bench::set_threads;

// One solver per law type, built once and shared by the 1- and 2-thread runs.
template <class Law>
pdem::Solver<Law>& dc_solver() {
  static std::unique_ptr<pdem::Solver<Law>> s;
  if (!s) {
    const pdem::Scene scene = dc_scene();
    const pdem::Horizon hz(scene.h(), 3.0);
    pdem::SolverConfig cfg;
    cfg.quiet = true;
    s = std::make_unique<pdem::Solver<Law>>(scene, make_law<Law>(hz), cfg);
    s->set_displacement([](const pdem::Vec3d& X) { return pdem::Vec3d(1e-4 * X.x(), 0, 0); });
  }
  return *s;
}

// The plain CSR loop over a solver's families, in its scalar type T.
template <class T>
class PlainLoop {
public:
  template <class S>
  explicit PlainLoop(const S& s)
      : m_off(s.families().offsets), m_nbr(s.families().neighbors), m_broken(m_nbr.size(), 0) {
    const auto& st = s.state();
    const std::size_t n = st.size();
    for (auto* a : {&m_x, &m_y, &m_z, &m_fx, &m_fy, &m_fz}) a->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      m_x[i] = st.X.x[i] + st.u.x[i];
      m_y[i] = st.X.y[i] + st.u.y[i];
      m_z[i] = st.X.z[i] + st.u.z[i];
    }
    m_r0.resize(m_nbr.size());
    for (std::size_t i = 0; i < n; ++i)
      for (auto k = m_off[i]; k < m_off[i + 1]; ++k) {
        const std::size_t j = m_nbr[std::size_t(k)];
        const double dx = double(st.X.x[j]) - double(st.X.x[i]), dy = double(st.X.y[j]) - double(st.X.y[i]),
                     dz = double(st.X.z[j]) - double(st.X.z[i]);
        m_r0[std::size_t(k)] = float(std::sqrt(dx * dx + dy * dy + dz * dz));
      }
    m_cv = T(5.7e17) * st.volume[0];
  }

  void run() {
    const std::size_t n = m_x.size();
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      T ax = 0, ay = 0, az = 0;
      const T xa = m_x[a], ya = m_y[a], za = m_z[a];
      for (auto q = m_off[a]; q < m_off[a + 1]; ++q) {
        const std::size_t b = m_nbr[std::size_t(q)];
        const T dx = m_x[b] - xa, dy = m_y[b] - ya, dz = m_z[b] - za;
        const T r = std::sqrt(dx * dx + dy * dy + dz * dz);
        const T rr = m_r0[std::size_t(q)];
        const T sfac = m_broken[std::size_t(q)] ? T(0) : m_cv * (r - rr) / (rr * r);
        ax += sfac * dx;
        ay += sfac * dy;
        az += sfac * dz;
      }
      m_fx[a] = ax;
      m_fy[a] = ay;
      m_fz[a] = az;
    }
    benchmark::DoNotOptimize(m_fx.data());
    benchmark::ClobberMemory();
  }

private:
  std::vector<pdem::offset_t> m_off;
  std::vector<pdem::index_t> m_nbr;
  std::vector<std::uint8_t> m_broken;
  std::vector<float> m_r0;
  std::vector<T> m_x, m_y, m_z, m_fx, m_fy, m_fz;
  T m_cv = 0;
};

// Times s.compute_forces() and, alternately in the same iterations, the
// plain loop on the same families: the counters of BM_BondForces.
template <class S>
void time_against_plain(benchmark::State& state, S& s) {
  using T = typename S::scalar_type;
  s.compute_forces();  // warm the caches (and the threads)
  PlainLoop<T> plain(s);
  plain.run();
  double pdem_seconds = 0.0, plain_seconds = 0.0;
  for (auto _ : state) {
    pdem_seconds += pdem::detail::seconds([&] {
      s.compute_forces();
      benchmark::DoNotOptimize(s.state().f.x.data());
      benchmark::ClobberMemory();
    });
    state.PauseTiming();
    plain_seconds += pdem::detail::seconds([&] { plain.run(); });
    state.ResumeTiming();
  }
  const double bonds = double(s.num_bonds());
  state.counters["bond_updates/s"] = benchmark::Counter(bonds * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["plain_updates/s"] = bonds * double(state.iterations()) / plain_seconds;
  state.counters["x_plain"] = plain_seconds / pdem_seconds;  // pdem's rate over the plain loop's
  state.counters["bond_updates/s/thread"] =
      benchmark::Counter(bonds * double(state.iterations()) / double(state.range(0)), benchmark::Counter::kIsRate);
  state.counters["bytes/bond"] = s.bond_bytes_per_bond();
  state.counters["nodes"] = double(s.num_nodes());
  state.counters["bonds"] = bonds;
  state.SetLabel(s.bond_blocks() ? "blocks" : "exact");
}

template <class Law>
void BM_BondForces(benchmark::State& state) {
  set_threads(int(state.range(0)));
  time_against_plain(state, dc_solver<Law>());
  set_threads(2);
}

// The bilinear law on a softened disc: the bonds of the nodes in a band
// |x| < 0.07 D across the loaded diameter (16 % of the bonds; a DC run at
// h = D/40 has 14 % of its bonds damaged after its peak) carry damage 0.3;
// the rest are intact. Every lattice row crosses the band. Against
// BondForces/Bilinear: what damage costs the loop (docs/performance.md).
template <class Law>
void BM_BondForcesSoftened(benchmark::State& state) {
  set_threads(int(state.range(0)));
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Scene scene = dc_scene();
  pdem::Solver<Law> s(scene, make_law<Law>(pdem::Horizon(scene.h(), 3.0)), cfg);
  s.set_displacement([](const pdem::Vec3d& X) { return pdem::Vec3d(1e-4 * X.x(), 0, 0); });
  auto& hist = s.bond_history();
  const auto& off = s.families().offsets;
  std::size_t softened = 0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    if (std::abs(double(s.state().X.x[i])) >= 0.07 * kD) continue;
    for (auto k = off[i]; k < off[i + 1]; ++k) hist[std::size_t(k)] = 0.3f;
    softened += std::size_t(off[i + 1] - off[i]);
  }
  time_against_plain(state, s);
  state.counters["softened"] = double(softened) / double(s.num_bonds());
  set_threads(2);
}

// The bond loop's cost per bond against the specimen size, 1 thread: the DC
// disc at N nodes across (h = D/N). A row's neighbour records span its +-3
// lattice layers, from about 20 KB at N = 24 to 1.5 MB at N = 96: a cost per
// bond that rose with N would say the loop waits for memory.
template <class Law>
void BM_BondForcesBySize(benchmark::State& state) {
  set_threads(1);
  const double h = kD / double(state.range(0));
  pdem::Scene scene(h);
  scene.add_body(pdem::Cylinder({0, 0, 0}, {0, 1, 0}, 0.5 * kD, kT), pdem::Material{}, "disc");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  pdem::Solver<Law> s(scene, make_law<Law>(pdem::Horizon(h, 3.0)), cfg);
  s.set_displacement([](const pdem::Vec3d& X) { return pdem::Vec3d(1e-4 * X.x(), 0, 0); });
  s.compute_forces();
  double seconds = 0.0;
  for (auto _ : state) {
    seconds += pdem::detail::seconds([&] {
      s.compute_forces();
      benchmark::DoNotOptimize(s.state().f.x.data());
      benchmark::ClobberMemory();
    });
  }
  const double bonds = double(s.num_bonds());
  state.counters["ns/bond"] = 1e9 * seconds / (bonds * double(state.iterations()));
  state.counters["nodes"] = double(s.num_nodes());
  set_threads(2);
}

}  // namespace

BENCHMARK(BM_BondForcesBySize<pdem::Pmb<double>>)->Name("BondForcesBySize/PMB/double")->ArgName("N")->Arg(24)->Arg(32)->Arg(48)->Arg(64)->Arg(96)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForcesBySize<pdem::Pmb<float>>)->Name("BondForcesBySize/PMB/float")->ArgName("N")->Arg(24)->Arg(32)->Arg(48)->Arg(64)->Arg(96)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForces<pdem::Pmb<double>>)->Name("BondForces/PMB/double")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForces<pdem::Pmb<float>>)->Name("BondForces/PMB/float")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForces<pdem::BilinearSoftening<double>>)->Name("BondForces/Bilinear/double")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForces<pdem::BilinearSoftening<float>>)->Name("BondForces/Bilinear/float")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK(BM_BondForcesSoftened<pdem::BilinearSoftening<double>>)->Name("BondForcesSoftened/Bilinear/double")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForcesSoftened<pdem::BilinearSoftening<float>>)->Name("BondForcesSoftened/Bilinear/float")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
