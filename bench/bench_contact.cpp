// DEM contact on the DC (Brazilian) specimen at the paper's resolution
// (docs/model.md 5.1: cylinder D = 50 mm, t = 25 mm along y, h = D/64, delta = 3h,
// about 103,000 nodes), bilinear bond law in double:
//
//   ContactStage/<scene>     the contact stage alone (list check, pair and wall
//                            evaluation, gather): listed pairs and contacts per
//                            second
//   ContactDetection/<scene> one rebuild of the candidate set and of the
//                            Verlet lists: time per rebuild
//   Step/<policy>/<scene>    a full solver step (bonds + contact + integration)
//
// Scenes: "intact" (the disc between two walls, compressed by 1e-4: every face
// neighbour overlaps but is bonded), "intact-unfiltered" (the same with
// ContactConfig::filter_candidates = false: every node is a candidate), and
// "fragmented" (every bond broken: a pure DEM packing of 103,000 spheres,
// compressed by 1e-3 so that every face neighbour is a Hertz contact).
// Step/NoContact/intact is the PD-only step; built against the headers from
// before the contact stage existed (-DPDEM_BENCH_PD_ONLY, only that benchmark
// compiles) it shows NoContact costs nothing.
//
//   bench_contact --benchmark_min_time=2 --benchmark_repetitions=3

#include "bench_common.hpp"
#include <pdem/pdem.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#if !defined(PDEM_BENCH_PD_ONLY) && !__has_include(<pdem/contact/hertz_mindlin.hpp>)
#define PDEM_BENCH_PD_ONLY 1
#endif

namespace {

constexpr double kD = 0.05;       // disc diameter [m]
constexpr double kT = 0.025;      // disc thickness [m]
constexpr double kH = kD / 64.0;  // paper resolution [m]

using Law = pdem::BilinearSoftening<double>;

using pdem_bench::set_threads;

pdem::Scene dc_scene() {
  pdem::Scene scene(kH);
  scene.add_body(pdem::Cylinder({0, 0, 0}, {0, 1, 0}, 0.5 * kD, kT), pdem::Material{}, "disc");
  return scene;
}

template <class S>
S* make_solver(double compression) {
  const pdem::Scene scene = dc_scene();
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  auto* s = new S(scene, Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(kH, 3.0), pdem::SofteningRule::energy_equivalent), cfg);
  s->set_displacement([compression](const pdem::Vec3d& X) { return pdem::Vec3d(-compression * X); });
  return s;
}

// ------------------------------------------------------------ PD only

pdem::Solver<Law>& pd_solver() {
  static std::unique_ptr<pdem::Solver<Law>> s(make_solver<pdem::Solver<Law>>(1e-4));
  return *s;
}

void BM_StepPdOnly(benchmark::State& state) {
  set_threads(int(state.range(0)));
  auto& s = pd_solver();
  s.step();
  for (auto _ : state) {
    s.step();
    benchmark::ClobberMemory();
  }
  state.counters["nodes/s"] = benchmark::Counter(double(s.num_nodes()) * double(state.iterations()),
                                                 benchmark::Counter::kIsRate);
  state.counters["nodes"] = double(s.num_nodes());
  set_threads(2);
}

#ifndef PDEM_BENCH_PD_ONLY

using DemSolver = pdem::Solver<Law, pdem::HertzMindlin<double>>;
using Engine = pdem::detail::ContactEngine<double, pdem::HertzMindlin<double>>;

enum class Kind { intact, unfiltered, fragmented };

struct Dem {
  std::unique_ptr<DemSolver> solver;
  pdem::NodeState<double> state;  // a frozen copy for the stage-only benchmarks
  Engine engine{pdem::HertzMindlin<double>{}};
};

// The disc between two walls that touch its extreme nodes with a small
// overlap (1e-3 h), so there are wall contacts as in the DC test.
Dem& dem(Kind kind) {
  static std::map<Kind, std::unique_ptr<Dem>> cache;
  auto& d = cache[kind];
  if (d) return *d;
  d = std::make_unique<Dem>();
  const pdem::Scene scene = dc_scene();
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.contact.filter_candidates = kind != Kind::unfiltered;
  d->solver = std::make_unique<DemSolver>(scene, Law::from_material(4.5e6, 18e3, 12.0, pdem::Horizon(kH, 3.0), pdem::SofteningRule::energy_equivalent), cfg);
  DemSolver& s = *d->solver;
  if (kind == Kind::fragmented)
    for (auto& h : s.bond_history()) h = Law::broken_history();
  const double c = kind == Kind::fragmented ? 1e-3 : 1e-4;
  s.set_displacement([c](const pdem::Vec3d& X) { return pdem::Vec3d(-c * X); });
  double zmin = 1e9, zmax = -1e9;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    const double z = s.state().X.z[i] + s.state().u.z[i];
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  const double R = 0.5 * kH;
  s.add_wall({.point = {0, 0, zmin - R + 1e-3 * kH}, .normal = {0, 0, 1}, .velocity = {0, 0, 1e-3}, .name = "lower"});
  s.add_wall({.point = {0, 0, zmax + R - 1e-3 * kH}, .normal = {0, 0, -1}, .name = "upper"});
  s.compute_forces();
  // A stand-alone engine on a frozen copy of the state: the stage alone.
  d->state = s.state();
  d->engine.init(d->state, s.bodies(), s.h(), s.horizon().interior_bonds(), cfg.contact, s.radius());
  d->engine.add_wall(s.wall(0));
  d->engine.add_wall(s.wall(1));
  d->engine.set_history_dt(s.dt());
  d->engine.rebuild(d->state, s.families(), s.intact_bonds());
  return *d;
}

void BM_ContactStage(benchmark::State& state, Kind kind) {
  set_threads(int(state.range(0)));
  Dem& d = dem(kind);
  const auto& hist = d.solver->bond_history();
  auto intact = [&hist](pdem::offset_t k) { return !Law::is_broken(hist[std::size_t(k)]); };
  d.engine.compute(d.state, d.solver->families(), d.solver->intact_bonds(), intact);
  const long long r0 = d.engine.rebuilds();
  for (auto _ : state) {
    d.engine.compute(d.state, d.solver->families(), d.solver->intact_bonds(), intact);
    benchmark::ClobberMemory();
  }
  const double it = double(state.iterations());
  state.counters["listed_pairs/s"] =
      benchmark::Counter(double(d.engine.num_listed_pairs()) * it, benchmark::Counter::kIsRate);
  state.counters["contacts/s"] = benchmark::Counter(double(d.engine.num_contacts()) * it, benchmark::Counter::kIsRate);
  state.counters["candidates"] = double(d.engine.num_candidates());
  state.counters["listed_pairs"] = double(d.engine.num_listed_pairs());
  state.counters["contacts"] = double(d.engine.num_contacts());
  state.counters["rebuilds"] = double(d.engine.rebuilds() - r0);
  set_threads(2);
}

void BM_ContactDetection(benchmark::State& state, Kind kind) {
  set_threads(int(state.range(0)));
  Dem& d = dem(kind);
  for (auto _ : state) {
    d.engine.rebuild(d.state, d.solver->families(), d.solver->intact_bonds());
    benchmark::ClobberMemory();
  }
  state.counters["candidates"] = double(d.engine.num_candidates());
  state.counters["listed_pairs"] = double(d.engine.num_listed_pairs());
  set_threads(2);
}

void BM_StepDem(benchmark::State& state, Kind kind) {
  set_threads(int(state.range(0)));
  DemSolver& s = *dem(kind).solver;
  s.step();
  const long long r0 = s.contact_rebuilds();
  for (auto _ : state) {
    s.step();
    benchmark::ClobberMemory();
  }
  state.counters["nodes/s"] = benchmark::Counter(double(s.num_nodes()) * double(state.iterations()),
                                                 benchmark::Counter::kIsRate);
  state.counters["contacts"] = double(s.num_contacts());
  state.counters["rebuilds"] = double(s.contact_rebuilds() - r0);
  set_threads(2);
}

#endif

}  // namespace

BENCHMARK(BM_StepPdOnly)->Name("Step/NoContact/intact")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

#ifndef PDEM_BENCH_PD_ONLY
BENCHMARK_CAPTURE(BM_StepDem, intact, Kind::intact)->Name("Step/HertzMindlin/intact")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StepDem, unfiltered, Kind::unfiltered)->Name("Step/HertzMindlin/intact-unfiltered")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StepDem, fragmented, Kind::fragmented)->Name("Step/HertzMindlin/fragmented")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContactStage, intact, Kind::intact)->Name("ContactStage/intact")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContactStage, unfiltered, Kind::unfiltered)->Name("ContactStage/intact-unfiltered")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContactStage, fragmented, Kind::fragmented)->Name("ContactStage/fragmented")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContactDetection, intact, Kind::intact)->Name("ContactDetection/intact")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContactDetection, unfiltered, Kind::unfiltered)->Name("ContactDetection/intact-unfiltered")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContactDetection, fragmented, Kind::fragmented)->Name("ContactDetection/fragmented")->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
#endif

BENCHMARK_MAIN();
