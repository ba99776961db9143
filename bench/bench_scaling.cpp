// How the cost of a PD time step grows with the node count, and the memory
// it takes: the DC disc (D = 50 mm, t = 25 mm along y) at h = D/32, D/48 and
// D/64 (the paper), and the stack of three such discs (centres at z = 25,
// 75 and 125 mm, docs/model.md 5.2) at D/48 and D/64 (the paper, about 310,000
// nodes). PMB in double, no contact, velocity Verlet; one full step
// (kick, drift, bond forces, kick, watchdog) per iteration.
//
// Counters: bond_updates/s, nodes/s (node steps per second), the memory the
// solver holds (resident set growth while it exists, from
// /proc/self/status VmRSS) and the process's peak resident set (VmHWM).
// The sizes run smallest first, so the peak after each is that size's peak.
//
//   bench_scaling --benchmark_min_time=0.5

#include "bench_common.hpp"
#include <pdem/pdem.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

constexpr double kD = 0.05, kT = 0.025;

using pdem_bench::set_threads;

// A "VmRSS:" or "VmHWM:" line of /proc/self/status [MB]; 0 where unavailable.
double status_mb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::string(key).size())) / 1024.0;
  return 0.0;
}

pdem::Scene make_scene(int discs, int per_diameter) {
  pdem::Scene s(kD / per_diameter);
  for (int k = 0; k < discs; ++k)
    s.add_body(pdem::Cylinder({0, 0, (0.5 + k) * kD}, {0, 1, 0}, 0.5 * kD, kT), pdem::Material{},
               "disc" + std::to_string(k));
  return s;
}

// range(0): discs, range(1): nodes per diameter, range(2): threads.
void BM_Step(benchmark::State& state) {
  const int discs = int(state.range(0)), nd = int(state.range(1));
  set_threads(int(state.range(2)));
  const double rss0 = status_mb("VmRSS:");
  using Law = pdem::Pmb<double>;
  std::unique_ptr<pdem::Solver<Law>> s;
  {
    const pdem::Scene scene = make_scene(discs, nd);
    const pdem::Horizon hz(scene.h(), 3.0);
    pdem::SolverConfig cfg;
    cfg.quiet = true;
    cfg.dt = 1e-6;
    s = std::make_unique<pdem::Solver<Law>>(scene, Law::from_material(4.5e6, 12.0, hz), cfg);
  }
  const double lx = 2.0 * std::numbers::pi / kD;
  s->set_velocity([&](const pdem::Vec3d& X) { return pdem::Vec3d(1e-3 * std::sin(lx * X.x()), 0, 0); });
  s->step();
  const double rss1 = status_mb("VmRSS:");
  for (auto _ : state) {
    s->step();
    benchmark::DoNotOptimize(s->state().u.x.data());
  }
  const double it = double(state.iterations());
  state.counters["bond_updates/s"] = benchmark::Counter(double(s->num_bonds()) * it, benchmark::Counter::kIsRate);
  state.counters["nodes/s"] = benchmark::Counter(double(s->num_nodes()) * it, benchmark::Counter::kIsRate);
  state.counters["nodes"] = double(s->num_nodes());
  state.counters["bonds"] = double(s->num_bonds());
  state.counters["solver_MB"] = rss1 - rss0;
  state.counters["peak_RSS_MB"] = status_mb("VmHWM:");
  state.counters["bytes/bond"] = s->bond_bytes_per_bond();
  set_threads(2);
}

}  // namespace

// {discs, nodes per diameter, threads}, smallest problem first.
BENCHMARK(BM_Step)
    ->Name("Step/PMB/double")
    ->ArgNames({"discs", "per_D", "threads"})
    ->Args({1, 32, 1})->Args({1, 32, 2})
    ->Args({1, 48, 1})->Args({1, 48, 2})
    ->Args({1, 64, 1})->Args({1, 64, 2})
    ->Args({3, 48, 1})->Args({3, 48, 2})
    ->Args({3, 64, 1})->Args({3, 64, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
