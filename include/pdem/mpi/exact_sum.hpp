#pragma once
/// The exact, decomposition-independent global sum over MPI ranks
/// (parallel::ExactSum): every rank's accumulator state is summed
/// element-wise with an integer MPI_Allreduce (exact, so the result does
/// not depend on the reduction's order or tree), and every rank gets the
/// same bits as one accumulator fed every term would give, on any number of
/// ranks and any distribution of the terms. Needs MPI (target pdem::mpi).
///
/// @code
/// pdem::parallel::ExactSum s;
/// for (owned node i) s.add(f_wall_z[i]);
/// const double F = pdem::mpi::allreduce(s, MPI_COMM_WORLD);  // the serial sum's bits on every rank
/// @endcode

#include <pdem/errors.hpp>
#include <pdem/parallel/exact_sum.hpp>

#include <mpi.h>

#include <array>
#include <cstdint>
#include <string>

namespace pdem::mpi {

/// Replaces `s` on every rank of `comm` by the merge of all ranks'
/// accumulators and returns its value. Collective. Throws
/// pdem::InvalidArgument naming the MPI error code when the reduction
/// returns one (under MPI_ERRORS_RETURN; MPI's default handler aborts).
inline double allreduce(parallel::ExactSum& s, MPI_Comm comm) {
  const auto local = s.state();
  std::array<std::int64_t, parallel::ExactSum::state_size> global{};
  const int rc = MPI_Allreduce(local.data(), global.data(), int(local.size()), MPI_INT64_T, MPI_SUM, comm);
  if (rc != MPI_SUCCESS) throw InvalidArgument("MPI_Allreduce", std::to_string(rc), "the exact sum's reduction failed");
  s = parallel::ExactSum::from_state(global);
  return s.value();
}

}  // namespace pdem::mpi
