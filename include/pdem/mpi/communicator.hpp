#pragma once
/// parallel::Communicator over MPI (target pdem::mpi): the transport of
/// Solver::distribute. Gathers are MPI_Allgatherv, sums an integer
/// MPI_Allreduce, counts MPI_Alltoall, messages non-blocking point to
/// point. Every MPI error
/// code becomes a pdem::InvalidArgument naming the call (under
/// MPI_ERRORS_RETURN; MPI's default handler aborts the job first).
///
/// @code
/// MPI_Init(&argc, &argv);
/// {
///   pdem::mpi::Communicator comm(MPI_COMM_WORLD);
///   solver.distribute(pdem::parallel::rcb_across_rows(solver, comm.size()).owner, comm);
///   solver.run(steps);
/// }
/// MPI_Finalize();
/// @endcode

#include <pdem/errors.hpp>
#include <pdem/parallel/communicator.hpp>

#include <mpi.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace pdem::mpi {

class Communicator final : public parallel::Communicator {
public:
  /// Works on `comm` (not duplicated; it must outlive this object).
  explicit Communicator(MPI_Comm comm) : m_comm(comm) {
    check(MPI_Comm_rank(comm, &m_rank), "MPI_Comm_rank");
    check(MPI_Comm_size(comm, &m_size), "MPI_Comm_size");
  }
  int rank() const noexcept override { return m_rank; }
  int size() const noexcept override { return m_size; }
  MPI_Comm comm() const noexcept { return m_comm; }
  /// Wall time spent inside this object's calls so far [s] (waiting for
  /// the other ranks included).
  double seconds() const noexcept { return m_seconds; }
  /// The part of seconds() spent in the point-to-point exchanges
  /// (start_exchange, progress, finish_exchange) [s].
  double exchange_seconds() const noexcept { return m_p2p; }

  void allgather(std::span<const double> mine, std::vector<double>& all, std::vector<int>& counts) override {
    const Timer t(m_seconds);
    const int n = int(mine.size());
    counts.resize(std::size_t(m_size));
    check(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, m_comm), "MPI_Allgather");
    m_displ.resize(std::size_t(m_size));
    std::size_t total = 0;
    for (int q = 0; q < m_size; ++q) {
      m_displ[std::size_t(q)] = int(total);
      total += std::size_t(counts[std::size_t(q)]);
    }
    all.resize(total);
    check(MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), m_displ.data(), MPI_DOUBLE, m_comm),
          "MPI_Allgatherv");
  }

  void gather(std::span<const double> mine, std::vector<double>& all, std::vector<int>& counts, int root) override {
    const Timer t(m_seconds);
    const int n = int(mine.size());
    const bool is_root = m_rank == root;
    counts.assign(is_root ? std::size_t(m_size) : 0, 0);
    check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, m_comm), "MPI_Gather");
    std::size_t total = 0;
    m_displ.assign(is_root ? std::size_t(m_size) : 0, 0);
    for (std::size_t q = 0; q < counts.size(); ++q) {
      m_displ[q] = int(total);
      total += std::size_t(counts[q]);
    }
    all.resize(total);
    check(MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), m_displ.data(), MPI_DOUBLE, root, m_comm),
          "MPI_Gatherv");
  }

  void allreduce_sum(std::span<std::int64_t> v) override {
    const Timer t(m_seconds);
    check(MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_INT64_T, MPI_SUM, m_comm), "MPI_Allreduce");
  }

  void alltoall(std::span<const std::int64_t> send, std::span<std::int64_t> recv) override {
    const Timer t(m_seconds);
    if (send.size() != std::size_t(m_size) || recv.size() != std::size_t(m_size))
      throw InvalidArgument("mpi::Communicator::alltoall counts", std::to_string(send.size()),
                            "one count a rank: " + std::to_string(m_size));
    check(MPI_Alltoall(send.data(), 1, MPI_INT64_T, recv.data(), 1, MPI_INT64_T, m_comm), "MPI_Alltoall");
  }

  void exchange(std::span<const std::vector<double>> send, std::span<std::vector<double>> recv) override {
    start_exchange(send, recv);
    finish_exchange();
  }
  void start_exchange(std::span<const std::vector<double>> send, std::span<std::vector<double>> recv) override {
    const Timer t(m_seconds), t2(m_p2p);
    if (!m_req.empty())
      throw InvalidArgument("mpi::Communicator::start_exchange", std::to_string(m_req.size()) + " messages pending",
                            "finish the previous exchange first");
    for (std::size_t q = 0; q < recv.size(); ++q) {
      if (int(q) == m_rank || recv[q].empty()) continue;
      m_req.emplace_back();
      check(MPI_Irecv(recv[q].data(), int(recv[q].size()), MPI_DOUBLE, int(q), kTag, m_comm, &m_req.back()),
            "MPI_Irecv");
    }
    for (std::size_t q = 0; q < send.size(); ++q) {
      if (int(q) == m_rank || send[q].empty()) continue;
      m_req.emplace_back();
      check(MPI_Isend(send[q].data(), int(send[q].size()), MPI_DOUBLE, int(q), kTag, m_comm, &m_req.back()),
            "MPI_Isend");
      m_bytes += send[q].size() * sizeof(double);
    }
  }
  void progress() override {
    if (m_req.empty()) return;
    const Timer t(m_seconds), t2(m_p2p);
    int done = 0;
    check(MPI_Testall(int(m_req.size()), m_req.data(), &done, MPI_STATUSES_IGNORE), "MPI_Testall");
  }
  void finish_exchange() override {
    const Timer t(m_seconds), t2(m_p2p);
    check(MPI_Waitall(int(m_req.size()), m_req.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
    m_req.clear();
  }

private:
  static constexpr int kTag = 7102;
  struct Timer {
    double& total;
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    explicit Timer(double& s) : total(s) {}
    ~Timer() { total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  };
  static void check(int rc, const char* what) {
    if (rc != MPI_SUCCESS) throw InvalidArgument(what, std::to_string(rc), "failed (pdem::mpi::Communicator)");
  }
  MPI_Comm m_comm;
  int m_rank = 0, m_size = 1;
  std::vector<int> m_displ;
  std::vector<MPI_Request> m_req;
  double m_seconds = 0.0, m_p2p = 0.0;
};

}  // namespace pdem::mpi
