// Bond-force step on the DC (Brazilian) specimen at the paper's resolution
// (MODEL.md 5.1: cylinder D = 50 mm, t = 25 mm along y, h = D/64, delta = 3h:
// about 103,000 nodes and 11.7 million directed bonds), for PMB and the
// bilinear law, float and double, 1 and 2 threads.
//
// Reports directed bond updates per second ("bond_updates/s") and the bond
// storage per directed bond ("bytes/bond"). The displacement is a small
// homogeneous stretch (1e-4), so no bond breaks and every iteration does the
// same work.
//
//   bench_bonds --benchmark_min_time=1 --benchmark_repetitions=3

#include "bench_common.hpp"
#include <pdem/pdem.hpp>

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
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

template <class Law>
void BM_BondForces(benchmark::State& state) {
  set_threads(int(state.range(0)));
  auto& s = dc_solver<Law>();
  s.compute_forces();  // warm the caches (and the threads)
  for (auto _ : state) {
    s.compute_forces();
    benchmark::DoNotOptimize(s.state().f.x.data());
    benchmark::ClobberMemory();
  }
  const double bonds = double(s.num_bonds());
  state.counters["bond_updates/s"] = benchmark::Counter(bonds * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bond_updates/s/thread"] =
      benchmark::Counter(bonds * double(state.iterations()) / double(state.range(0)), benchmark::Counter::kIsRate);
  state.counters["bytes/bond"] = s.bond_bytes_per_bond();
  state.counters["nodes"] = double(s.num_nodes());
  state.counters["bonds"] = bonds;
  set_threads(2);
}

}  // namespace

BENCHMARK(BM_BondForces<pdem::Pmb<double>>)->Name("BondForces/PMB/double")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForces<pdem::Pmb<float>>)->Name("BondForces/PMB/float")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForces<pdem::BilinearSoftening<double>>)->Name("BondForces/Bilinear/double")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BondForces<pdem::BilinearSoftening<float>>)->Name("BondForces/Bilinear/float")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
