// parallel::ExactSum: the exact sum where plain summation loses it (known
// binary values), the same bits for any order and any split into merged
// accumulators, exact on sums of scaled integers whose value is known, and
// IEEE results for infinities and NaN.
#include <doctest/doctest.h>

#include <pdem/parallel/exact_sum.hpp>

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
