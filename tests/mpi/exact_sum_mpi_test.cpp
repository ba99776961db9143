// pdem::mpi::allreduce of parallel::ExactSum, run by ctest on 1, 2, 3 and 4
// ranks: each rank adds its share of 20,000 terms (the same pseudo-random
// terms on every rank), under two different distributions of the terms
// (blocks and round robin); every rank gets bitwise the sum one
// accumulator of all the terms gives, which is what a serial run computes.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <pdem/mpi/exact_sum.hpp>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace {

std::vector<double> terms() {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-80, 80);
  std::vector<double> v(20000);
  for (auto& x : v) x = std::ldexp(mant(rng), expo(rng));
  return v;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("mpi exact sum: every rank gets the serial sum's bits, for two distributions of the terms") {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const auto v = terms();
  pdem::parallel::ExactSum serial;
  for (double x : v) serial.add(x);
  const double want = serial.value();

  pdem::parallel::ExactSum blocks, robin;
  const std::size_t n = v.size(), per = (n + std::size_t(size) - 1) / std::size_t(size);
  for (std::size_t k = std::size_t(rank) * per; k < std::min(n, std::size_t(rank + 1) * per); ++k) blocks.add(v[k]);
  for (std::size_t k = std::size_t(rank); k < n; k += std::size_t(size)) robin.add(v[k]);
  const double b = pdem::mpi::allreduce(blocks, MPI_COMM_WORLD);
  const double r = pdem::mpi::allreduce(robin, MPI_COMM_WORLD);
  CAPTURE(rank);
  CAPTURE(size);
  CHECK(same_bits(b, want));
  CHECK(same_bits(r, want));
}

#include "mpi_doctest_main.hpp"
