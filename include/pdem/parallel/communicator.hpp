#pragma once
/// What a distributed solver needs from the transport between its ranks
/// (Solver::distribute, docs/scaling.md): gathers in rank order, exact
/// integer sums, and messages between pairs of ranks whose sizes both
/// sides know. pdem::mpi::Communicator implements it over MPI;
/// SerialCommunicator is the one-rank case and needs no MPI. A handful of
/// calls per step go through it (virtual calls, outside every node loop).
///
/// @code
/// pdem::mpi::Communicator comm(MPI_COMM_WORLD);
/// solver.distribute(pdem::parallel::rcb_across_rows(solver, comm.size()).owner, comm);
/// solver.run(1000);   // every rank steps its own nodes, bitwise the serial run's
/// @endcode

#include <pdem/errors.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pdem::parallel {

class Communicator {
public:
  virtual ~Communicator() = default;
  /// This rank, in [0, size()).
  virtual int rank() const noexcept = 0;
  /// Number of ranks.
  virtual int size() const noexcept = 0;
  /// Every rank's `mine`, concatenated in rank order, into `all` on every
  /// rank; `counts[q]` is rank q's length. Collective.
  virtual void allgather(std::span<const double> mine, std::vector<double>& all, std::vector<int>& counts) = 0;
  /// Every rank's `mine`, concatenated in rank order, into `all` on rank
  /// `root` alone, with `counts[q]` rank q's length; elsewhere both are
  /// left empty. Collective: the outputs that one rank writes
  /// (Solver::collect). The default gathers to every rank and drops the
  /// result off the root.
  virtual void gather(std::span<const double> mine, std::vector<double>& all, std::vector<int>& counts, int root) {
    allgather(mine, all, counts);
    if (rank() != root) {
      all.clear();
      counts.clear();
    }
  }
  /// The element-wise sum over the ranks of `v`, in place, on every rank
  /// (integers: exact, in any order). Collective.
  virtual void allreduce_sum(std::span<std::int64_t> v) = 0;
  /// For every rank q: sends the count `send[q]` to q and receives q's
  /// count for this rank into `recv[q]` (both of size()): the sizes of an
  /// exchange() that only the senders know. Collective. The default
  /// gathers every rank's whole row (size() numbers a rank).
  virtual void alltoall(std::span<const std::int64_t> send, std::span<std::int64_t> recv) {
    const std::size_t P = std::size_t(size()), me = std::size_t(rank());
    if (send.size() != P || recv.size() != P)
      throw InvalidArgument("Communicator::alltoall counts", std::to_string(send.size()),
                            "one count a rank: " + std::to_string(P));
    std::vector<double> mine(send.begin(), send.end()), all;
    std::vector<int> counts;
    allgather(mine, all, counts);
    for (std::size_t q = 0; q < P; ++q) recv[q] = std::int64_t(all[q * P + me]);
  }
  /// For every other rank q: sends `send[q]` to q and receives q's message
  /// into `recv[q]`, which the caller has sized to what q sends (an empty
  /// buffer: no message). Both sides must agree on the sizes. Collective
  /// over the ranks that exchange.
  virtual void exchange(std::span<const std::vector<double>> send, std::span<std::vector<double>> recv) = 0;
  /// exchange() in two halves, to overlap it with work: start_exchange
  /// posts the messages (neither buffer may be touched until
  /// finish_exchange() returns), progress() lets them advance (call it now
  /// and then in between), finish_exchange() waits for them. The default
  /// does the whole exchange in start_exchange.
  virtual void start_exchange(std::span<const std::vector<double>> send, std::span<std::vector<double>> recv) {
    exchange(send, recv);
  }
  virtual void progress() {}
  virtual void finish_exchange() {}
  /// Bytes this rank has sent through exchange() so far.
  std::size_t bytes_sent() const noexcept { return m_bytes; }

protected:
  std::size_t m_bytes = 0;
};

/// One rank: the gathers copy, the sums are the values, nothing is sent.
class SerialCommunicator final : public Communicator {
public:
  int rank() const noexcept override { return 0; }
  int size() const noexcept override { return 1; }
  void allgather(std::span<const double> mine, std::vector<double>& all, std::vector<int>& counts) override {
    all.assign(mine.begin(), mine.end());
    counts.assign(1, int(mine.size()));
  }
  void allreduce_sum(std::span<std::int64_t>) override {}
  void exchange(std::span<const std::vector<double>> send, std::span<std::vector<double>> recv) override {
    if (send.size() > 1 || recv.size() > 1)
      throw InvalidArgument("SerialCommunicator::exchange ranks", std::to_string(send.size()),
                            "a serial run has one rank and no neighbour");
  }
};

}  // namespace pdem::parallel
