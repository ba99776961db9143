// Downstream smoke test of the installed MPI component (pdem::mpi): the MPI
// headers compile and link, and on one rank the exact global sum of terms
// that cancel in floating point is the exact value (1e16 + 1 - 1e16 = 1).
#include <pdem/mpi/exact_sum.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  pdem::parallel::ExactSum s;
  s.add(1e16);
  s.add(1.0);
  s.add(-1e16);
  const double v = pdem::mpi::allreduce(s, MPI_COMM_WORLD);
  MPI_Finalize();
  std::printf("pdem::mpi consumer: exact sum %g\n", v);
  return v == 1.0 ? 0 : 1;
}
