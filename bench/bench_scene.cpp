// Scene construction for DEM packings: Scene::add_sphere's overlap check
// on a loose polydisperse grid of N spheres (radii 0.8-1.0 mm, spacing
// 2.2 mm, none overlapping) beside a lattice slab. The check goes through
// hashed cells, so the rate (spheres/s) should not fall with N.
//
//   bench_scene --benchmark_min_time=0.5

#include <pdem/pdem.hpp>

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

void SceneAddSpheres(benchmark::State& state) {
  const int n = int(state.range(0));
  const int side = int(std::ceil(std::cbrt(double(n))));
  for (auto _ : state) {
    pdem::Scene scene(1e-3);
    scene.add_body(pdem::Box({-20e-3, -20e-3, -20e-3}, {0.0, 0.0, -2e-3}), pdem::Material{}, "slab");
    int k = 0;
    for (int a = 0; a < side && k < n; ++a)
      for (int b = 0; b < side && k < n; ++b)
        for (int c = 0; c < side && k < n; ++c, ++k)
          scene.add_sphere({a * 2.2e-3, b * 2.2e-3, c * 2.2e-3}, 1e-3 * (0.8 + 0.1 * ((a + b + c) % 3)),
                           pdem::Material{});
    benchmark::DoNotOptimize(scene.num_nodes());
  }
  state.counters["spheres/s"] = benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(SceneAddSpheres)->Arg(1000)->Arg(8000)->Arg(64000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
