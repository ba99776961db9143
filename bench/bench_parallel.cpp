// The distributed run's serial building blocks (parallel/): the cost of an
// exact, order-independent sum per term against a plain double sum, and of
// the recursive coordinate bisection of a DC-sized lattice.
//
//   ./build-bench/bench/bench_parallel
#include <pdem/parallel/exact_sum.hpp>
#include <pdem/parallel/rcb.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <random>
#include <vector>

namespace {

std::vector<double> terms(std::size_t n) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-40, 40);
  std::vector<double> v(n);
  for (auto& x : v) x = std::ldexp(mant(rng), expo(rng));
  return v;
}

void BM_ExactSum(benchmark::State& state) {
  const auto v = terms(std::size_t(state.range(0)));
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    pdem::parallel::ExactSum s;
    for (double x : v) s.add(x);
    benchmark::DoNotOptimize(s.value());
  }
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.counters["ns/term"] = 1e9 * t / (double(v.size()) * double(state.iterations()));
}

void BM_PlainSum(benchmark::State& state) {
  const auto v = terms(std::size_t(state.range(0)));
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    double s = 0.0;
    for (double x : v) s += x;
    benchmark::DoNotOptimize(s);
  }
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.counters["ns/term"] = 1e9 * t / (double(v.size()) * double(state.iterations()));
}

// A 64 x 32 x 64 box lattice (131,072 points, about the DC disc at N = 64)
// into 2 to 64 parts.
void BM_Rcb(benchmark::State& state) {
  std::vector<double> x, y, z, w;
  for (int k = 0; k < 64; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 64; ++i) {
        x.push_back(i);
        y.push_back(j);
        z.push_back(k);
        w.push_back(1.0 + double((i + j + k) % 7));
      }
  for (auto _ : state) {
    auto p = pdem::parallel::rcb(x, y, z, w, int(state.range(0)));
    benchmark::DoNotOptimize(p.owner.data());
    state.counters["imbalance"] = p.imbalance();
  }
}

}  // namespace

BENCHMARK(BM_ExactSum)->Arg(1000)->Arg(100000);
BENCHMARK(BM_PlainSum)->Arg(1000)->Arg(100000);
BENCHMARK(BM_Rcb)->Arg(2)->Arg(4)->Arg(64)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
