// Family construction (docs/model.md 1) on the DC specimen at the paper's
// resolution (about 103,000 nodes, 11.7 million directed bonds), for both
// neighbour searches, 1 and 2 threads; and the whole solver set-up
// (families, lattice stencil, stable time step, first force evaluation).
//
// Reports nodes per second and bonds per second of construction.
//
//   bench_families --benchmark_min_time=0.5

#include "bench_common.hpp"
#include <pdem/pdem.hpp>

#include <benchmark/benchmark.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using pdem_bench::set_threads;

const pdem::Scene& dc_scene() {
  static const pdem::Scene scene = [] {
    pdem::Scene s(0.05 / 64.0);
    s.add_body(pdem::Cylinder({0, 0, 0}, {0, 1, 0}, 0.025, 0.025), pdem::Material{}, "disc");
    return s;
  }();
  return scene;
}

template <class Search>
void BM_Families(benchmark::State& state) {
  set_threads(int(state.range(0)));
  const pdem::Scene& scene = dc_scene();
  const pdem::PointSet pts{scene.x(), scene.y(), scene.z(), scene.body_of()};
  const double delta = 3.0 * scene.h();
  std::size_t bonds = 0;
  for (auto _ : state) {
    pdem::Families f = Search{}.build(pts, delta);
    bonds = f.num_bonds();
    benchmark::DoNotOptimize(f.neighbors.data());
  }
  const double it = double(state.iterations());
  state.counters["nodes/s"] = benchmark::Counter(double(scene.num_nodes()) * it, benchmark::Counter::kIsRate);
  state.counters["bonds/s"] = benchmark::Counter(double(bonds) * it, benchmark::Counter::kIsRate);
  state.counters["bonds"] = double(bonds);
  set_threads(2);
}

// Everything the Solver constructor does: families, the lattice stencil of
// each bond, family volumes, the stable time step and one force evaluation.
template <class T>
void BM_SolverSetup(benchmark::State& state) {
  set_threads(int(state.range(0)));
  const pdem::Scene& scene = dc_scene();
  const pdem::Horizon hz(scene.h(), 3.0);
  const auto law = pdem::Pmb<T>::from_material(4.5e6, 12.0, hz);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  std::size_t bonds = 0;
  for (auto _ : state) {
    pdem::Solver<pdem::Pmb<T>> s(scene, law, cfg);
    bonds = s.num_bonds();
    benchmark::DoNotOptimize(s.state().f.x.data());
  }
  state.counters["nodes/s"] =
      benchmark::Counter(double(scene.num_nodes()) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bonds"] = double(bonds);
  set_threads(2);
}

}  // namespace

BENCHMARK(BM_Families<pdem::CellListSearch>)->Name("Families/CellList")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Families<pdem::KdTreeSearch>)->Name("Families/KdTree")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolverSetup<double>)->Name("SolverSetup/PMB/double")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolverSetup<float>)->Name("SolverSetup/PMB/float")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
