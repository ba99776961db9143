#pragma once
/// The halo exchange of a decomposition over MPI: each rank sends the
/// values of its nodes that other ranks hold as ghosts and receives its own
/// ghosts' values (parallel::HaloPlan), non-blocking, one message per pair
/// of neighbouring ranks, in the plan's ascending global order, so a
/// ghost's value is the owner's bits. This first form works on fields
/// indexed by global node id on every rank (each rank keeps the whole
/// array and writes only its nodes); a distributed solver's local
/// numbering will index the same lists. Needs MPI (target pdem::mpi).
///
/// @code
/// pdem::mpi::HaloExchange ex(plan, rank, MPI_COMM_WORLD);
/// ex.exchange(u_x);   // after the owners updated their u_x: the ghosts' u_x
/// @endcode

#include <pdem/errors.hpp>
#include <pdem/parallel/halo.hpp>

#include <mpi.h>

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace pdem::mpi {

class HaloExchange {
public:
  /// `plan` of every part (the same on every rank), this rank's part `rank`.
  HaloExchange(const parallel::HaloPlan& plan, int rank, MPI_Comm comm) : m_comm(comm), m_rank(rank) {
    int size = 0;
    MPI_Comm_size(comm, &size);
    if (int(plan.ghosts.size()) != size)
      throw InvalidArgument("mpi::HaloExchange plan parts", std::to_string(plan.ghosts.size()),
                            "must equal the communicator's size (" + std::to_string(size) + ")");
    for (int q = 0; q < size; ++q) {
      if (q == rank) continue;
      const auto& out = plan.send[std::size_t(rank)][std::size_t(q)];
      const auto& in = plan.send[std::size_t(q)][std::size_t(rank)];
      if (!out.empty()) m_out.push_back({q, out, {}});
      if (!in.empty()) m_in.push_back({q, in, {}});
    }
  }

  /// Fills this rank's ghosts of `field` (indexed by global node id) with
  /// their owners' values. Collective over the ranks that share a halo.
  void exchange(std::span<double> field) { exchange_fields({&field, 1}); }

  /// The same for several fields at once, in one message per neighbour
  /// (node by node, the fields interleaved): a vector's three components
  /// cost one message latency instead of three.
  void exchange(std::span<double> a, std::span<double> b, std::span<double> c) {
    const std::span<double> f[3] = {a, b, c};
    exchange_fields(f);
  }

  /// Bytes this rank has sent so far.
  std::size_t bytes_sent() const noexcept { return m_bytes; }
  /// Ranks this rank sends to.
  std::size_t neighbours() const noexcept { return m_out.size(); }

private:
  static constexpr int kTag = 7101;

  void exchange_fields(std::span<const std::span<double>> fields) {
    const std::size_t nf = fields.size();
    std::vector<MPI_Request> req;
    req.reserve(m_in.size() + m_out.size());
    for (auto& m : m_in) {
      m.buffer.resize(m.nodes.size() * nf);
      req.emplace_back();
      check(MPI_Irecv(m.buffer.data(), int(m.buffer.size()), MPI_DOUBLE, m.rank, kTag, m_comm, &req.back()), "MPI_Irecv");
    }
    for (auto& m : m_out) {
      m.buffer.resize(m.nodes.size() * nf);
      for (std::size_t k = 0; k < m.nodes.size(); ++k)
        for (std::size_t c = 0; c < nf; ++c) m.buffer[k * nf + c] = fields[c][std::size_t(m.nodes[k])];
      req.emplace_back();
      check(MPI_Isend(m.buffer.data(), int(m.buffer.size()), MPI_DOUBLE, m.rank, kTag, m_comm, &req.back()), "MPI_Isend");
      m_bytes += m.buffer.size() * sizeof(double);
    }
    check(MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
    for (const auto& m : m_in)
      for (std::size_t k = 0; k < m.nodes.size(); ++k)
        for (std::size_t c = 0; c < nf; ++c) fields[c][std::size_t(m.nodes[k])] = m.buffer[k * nf + c];
  }
  struct Message {
    int rank;
    std::vector<index_t> nodes;
    std::vector<double> buffer;
  };
  static void check(int rc, const char* what) {
    if (rc != MPI_SUCCESS) throw InvalidArgument(what, std::to_string(rc), "failed in the halo exchange");
  }
  MPI_Comm m_comm;
  int m_rank;
  std::vector<Message> m_out, m_in;
  std::size_t m_bytes = 0;
};

}  // namespace pdem::mpi
