// parallel::ExactSum: the exact sum where plain summation loses it (known
// binary values), the same bits for any order and any split into merged
// accumulators, exact on sums of scaled integers whose value is known, and
// IEEE results for infinities and NaN; detail::exact_sums_in over node
// spans as one accumulator over the same nodes, on any thread count.
#include <doctest/doctest.h>

#include <pdem/detail/parallel.hpp>
#include <pdem/parallel/exact_sum.hpp>

#include "../thread_count.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace {

using pdem::parallel::ExactSum;

double sum_of(const std::vector<double>& v) {
  ExactSum s;
  for (double x : v) s.add(x);
  return s.value();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("exact sum: what plain summation loses") {
  CHECK(sum_of({1e16, 1.0, -1e16}) == 1.0);  // plain: 0
  // The doubles nearest 0.1, 0.2 and 0.3 sum exactly to 2^-55 (plain
  // left-to-right: 2^-54, after rounding 0.1 + 0.2).
  CHECK(sum_of({0.1, 0.2, -0.3}) == std::ldexp(1.0, -55));
  CHECK(sum_of({1e308, 1e308, -1e308}) == 1e308);  // no overflow on the way
  const double tiny = std::numeric_limits<double>::denorm_min();
  CHECK(sum_of({tiny, tiny, tiny}) == 3 * tiny);
  CHECK(sum_of({std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), tiny}) == tiny);
  // Across the subnormal/normal boundary: the smallest normal less the
  // smallest subnormal is the largest subnormal.
  const double min_normal = std::numeric_limits<double>::min();
  CHECK(same_bits(sum_of({min_normal, -tiny}), std::nextafter(min_normal, 0.0)));
  CHECK(same_bits(sum_of({std::nextafter(min_normal, 0.0), tiny}), min_normal));
  CHECK(same_bits(sum_of({-0.0, 0.0, -0.0}), 0.0));
  CHECK(sum_of({}) == 0.0);
  CHECK(sum_of({-2.5, -0.5}) == -3.0);
}

TEST_CASE("exact sum: scaled integers sum to their known value exactly") {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> d(-(std::int64_t(1) << 40), std::int64_t(1) << 40);
  for (int scale : {-1074 + 41, -30, 0, 500}) {
    CAPTURE(scale);
    std::vector<double> v;
    std::int64_t exact = 0;  // 4,000 terms below 2^40: |sum| < 2^52, a double
    for (int k = 0; k < 4000; ++k) {
      const std::int64_t q = d(rng);
      exact += q;
      v.push_back(std::ldexp(double(q), scale));
    }
    CHECK(sum_of(v) == std::ldexp(double(exact), scale));
  }
}

TEST_CASE("exact sum: the same bits for any order and any split into merged accumulators") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-60, 60);
  std::vector<double> v;
  for (int k = 0; k < 5000; ++k) v.push_back(std::ldexp(mant(rng), expo(rng)));
  const double small = sum_of(v);
  long double plain = 0.0L;  // 64-bit mantissa, terms within 2^120 of each other: close
  for (double x : v) plain += x;
  CHECK(std::abs(double(plain) - small) <= 1e-15 * std::abs(small));
  // Pairs of terms 2^140 times larger that cancel: a long double sum loses
  // every small term under them (it gives 0 here), the exact sum none.
  for (int k = 0; k < 100; ++k) {
    const double big = std::ldexp(mant(rng), 200);
    v.push_back(big);
    v.push_back(-big);
  }
  const double ref = sum_of(v);
  CHECK(same_bits(ref, small));
  for (int trial = 0; trial < 20; ++trial) {
    CAPTURE(trial);
    std::shuffle(v.begin(), v.end(), rng);
    const int parts = 1 + trial % 4;
    std::vector<ExactSum> acc(static_cast<std::size_t>(parts));
    for (std::size_t k = 0; k < v.size(); ++k) acc[k % std::size_t(parts)].add(v[k]);
    std::vector<int> order(static_cast<std::size_t>(parts));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    ExactSum total;
    for (int p : order) total.merge(acc[std::size_t(p)]);
    CHECK(same_bits(total.value(), ref));
    CHECK(same_bits(sum_of(v), ref));
  }
}

TEST_CASE("exact sum: the element-wise sum of states is the merged accumulator (an integer MPI_SUM)") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-300, 300);
  std::vector<ExactSum> parts(4);
  ExactSum all;
  for (int k = 0; k < 3000; ++k) {
    const double x = std::ldexp(mant(rng), expo(rng));
    parts[std::size_t(k % 4)].add(x);
    all.add(x);
  }
  auto summed = [&] {
    std::array<std::int64_t, ExactSum::state_size> sum{};
    for (const auto& p : parts) {
      const auto st = p.state();
      for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += st[k];
    }
    return ExactSum::from_state(sum);
  };
  CHECK(summed().state() == all.state());
  CHECK(same_bits(summed().value(), all.value()));
  CHECK(std::isfinite(all.value()));
  parts[2].add(-std::numeric_limits<double>::infinity());
  CHECK(summed().value() == -std::numeric_limits<double>::infinity());
}

TEST_CASE("exact sum: infinities and NaN as IEEE addition") {
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(sum_of({1.0, inf, 2.0}) == inf);
  CHECK(sum_of({-inf, 1.0}) == -inf);
  CHECK(std::isnan(sum_of({inf, -inf})));
  CHECK(std::isnan(sum_of({1.0, std::numeric_limits<double>::quiet_NaN()})));
  ExactSum a, b;
  a.add(inf);
  b.add(-inf);
  a.merge(b);
  CHECK(std::isnan(a.value()));
  a.clear();
  a.add(4.0);
  CHECK(a.value() == 4.0);
}

TEST_CASE("exact sums over spans: the listed nodes' terms, the same bits on any thread count as one accumulator") {
  // detail::exact_sums_in walks ranges [spans[2k], spans[2k + 1]) (a
  // distributed rank's own nodes) with one accumulator a thread; the
  // reference is one ExactSum over the same terms, node by node.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-50, 50);
  const std::size_t n = 20000;
  std::vector<double> a(n), b(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = std::ldexp(mant(rng), expo(rng));
    b[i] = (i % 7 == 0) ? 0.0 : std::ldexp(mant(rng), expo(rng));  // zeros add nothing
  }
  // Spans: a long one (many pieces of 512), single nodes, adjacent ones,
  // one that ends at n; and none (every node).
  const std::vector<pdem::index_t> spans = {0, 1, 3, 1500, 1500, 1501, 4000, 4001, 9000, 15000, 19990, 20000};
  auto f = [&](std::size_t i, std::array<double, 2>& acc) {
    acc[0] += a[i];
    acc[1] += b[i];
  };
  for (const auto* sp : {&spans, static_cast<const std::vector<pdem::index_t>*>(nullptr)}) {
    ExactSum ra, rb;
    std::size_t taken = 0;
    for (std::size_t i = 0; i < n; ++i) {
      bool in = sp == nullptr;
      for (std::size_t k = 0; sp && k + 1 < sp->size(); k += 2) in = in || (i >= std::size_t((*sp)[k]) && i < std::size_t((*sp)[k + 1]));
      if (!in) continue;
      ++taken;
      ra.add(a[i]);
      rb.add(b[i]);
    }
    CHECK(taken == (sp ? 1 + 1497 + 1 + 1 + 6000 + 10 : n));
    const std::vector<pdem::index_t> none;
    for (int threads : {1, 2, 3, 4}) {
      CAPTURE(threads);
      pdem::test::ThreadCount tc(threads);
      auto e = pdem::detail::exact_sums_in<2>(n, sp ? *sp : none, f);
      CHECK(same_bits(e[0].value(), ra.value()));
      CHECK(same_bits(e[1].value(), rb.value()));
      // A threshold below the count: the parallel walk on every thread count.
      auto p = pdem::detail::exact_sums_in<2>(n, sp ? *sp : none, f, 16);
      CHECK(same_bits(p[0].value(), ra.value()));
      CHECK(same_bits(p[1].value(), rb.value()));
    }
  }
}
