// pdem::mpi::HaloExchange on 1-4 ranks: every rank computes the same RCB
// parts and halo plan of a 23 x 13 x 9 lattice (horizon 3 h), writes only
// its own nodes of a field, exchanges, and then holds its ghosts' values
// with the owners' bits (and nothing else of other ranks); the bytes sent
// are the plan's send lists. The same for three fields sent in one message.
// And the counts' all-to-all that sizes the contact lists' exchange.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <pdem/mpi/communicator.hpp>
#include <pdem/mpi/halo_exchange.hpp>
#include <pdem/search/cell_list.hpp>

#include <mpi.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <span>
#include <vector>

TEST_CASE("mpi halo exchange: ghosts hold their owners' values, bit for bit, and nothing else arrives") {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  std::vector<double> x, y, z, w;
  std::vector<int> body;
  for (int k = 0; k < 9; ++k)
    for (int j = 0; j < 13; ++j)
      for (int i = 0; i < 23; ++i) {
        x.push_back(i);
        y.push_back(j);
        z.push_back(k);
        w.push_back(1.0);
        body.push_back(0);
      }
  const auto fam = pdem::CellListSearch{}.build(pdem::PointSet{x, y, z, body}, 3.0);
  const auto part = pdem::parallel::rcb(x, y, z, w, size);
  const auto plan = pdem::parallel::bond_halo(fam, part.owner, size);
  pdem::mpi::HaloExchange ex(plan, rank, MPI_COMM_WORLD);

  const std::size_t n = x.size();
  auto value = [](std::size_t g) { return std::sin(double(g)) * 1e-3 + double(g); };
  std::vector<double> field(n, NAN);
  for (std::size_t g = 0; g < n; ++g)
    if (part.owner[g] == rank) field[g] = value(g);
  ex.exchange(field);

  const auto& ghosts = plan.ghosts[std::size_t(rank)];
  const std::set<pdem::index_t> is_ghost(ghosts.begin(), ghosts.end());
  std::size_t wrong = 0, stray = 0;
  for (std::size_t g = 0; g < n; ++g) {
    const double want = value(g);
    if (part.owner[g] == rank || is_ghost.count(pdem::index_t(g))) {
      if (std::memcmp(&field[g], &want, sizeof want) != 0) ++wrong;
    } else if (!std::isnan(field[g])) {
      ++stray;
    }
  }
  CAPTURE(rank);
  CAPTURE(size);
  CHECK(wrong == 0);
  CHECK(stray == 0);
  std::size_t expect = 0;
  for (int q = 0; q < size; ++q)
    if (q != rank) expect += plan.send[std::size_t(rank)][std::size_t(q)].size() * sizeof(double);
  CHECK(ex.bytes_sent() == expect);
  if (size == 1) CHECK(ghosts.empty());
  else CHECK_FALSE(ghosts.empty());

  // Three fields in one message per neighbour: each ghost gets each field's
  // owner value (no component mixed up), for three times the bytes.
  std::vector<double> fa(n, NAN), fb(n, NAN), fc(n, NAN);
  for (std::size_t g = 0; g < n; ++g)
    if (part.owner[g] == rank) fa[g] = value(g), fb[g] = -value(g), fc[g] = 0.5 * value(g) + 1.0;
  ex.exchange(fa, fb, fc);
  std::size_t wrong3 = 0;
  for (std::size_t g = 0; g < n; ++g) {
    if (part.owner[g] != rank && !is_ghost.count(pdem::index_t(g))) continue;
    const double want[3] = {value(g), -value(g), 0.5 * value(g) + 1.0};
    const double have[3] = {fa[g], fb[g], fc[g]};
    if (std::memcmp(want, have, sizeof want) != 0) ++wrong3;
  }
  CHECK(wrong3 == 0);
  CHECK(ex.bytes_sent() == 4 * expect);
}

namespace {
// The base class's alltoall (through allgather) over MPI's other calls.
struct DefaultAlltoall final : pdem::parallel::Communicator {
  pdem::mpi::Communicator& c;
  explicit DefaultAlltoall(pdem::mpi::Communicator& m) : c(m) {}
  int rank() const noexcept override { return c.rank(); }
  int size() const noexcept override { return c.size(); }
  void allgather(std::span<const double> mine, std::vector<double>& all, std::vector<int>& counts) override {
    c.allgather(mine, all, counts);
  }
  void allreduce_sum(std::span<std::int64_t> v) override { c.allreduce_sum(v); }
  void exchange(std::span<const std::vector<double>> s, std::span<std::vector<double>> r) override { c.exchange(s, r); }
};
}  // namespace

TEST_CASE("alltoall: rank q receives from rank r what r sent to q, over MPI and by the default through allgather") {
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  DefaultAlltoall base(comm);
  const int rank = comm.rank(), size = comm.size();
  for (pdem::parallel::Communicator* c : {static_cast<pdem::parallel::Communicator*>(&comm),
                                          static_cast<pdem::parallel::Communicator*>(&base)}) {
    const auto P = static_cast<std::size_t>(size);
    std::vector<std::int64_t> send(P), recv(P, -1);
    // Distinct values, above 2^31 (the counts are 64-bit).
    for (int q = 0; q < size; ++q) send[std::size_t(q)] = (std::int64_t(1) << 33) + 1000 * rank + q;
    c->alltoall(send, recv);
    long wrong = 0;
    for (int q = 0; q < size; ++q) wrong += recv[std::size_t(q)] == (std::int64_t(1) << 33) + 1000 * q + rank ? 0 : 1;
    CAPTURE(rank);
    CHECK(wrong == 0);
    std::vector<std::int64_t> short_recv(P + 1);
    CHECK_THROWS_AS(c->alltoall(send, short_recv), pdem::InvalidArgument);
  }
}

#include "mpi_doctest_main.hpp"
