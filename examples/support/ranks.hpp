#pragma once
/// The paper drivers under `mpirun -np K` (docs/scaling.md, "The drivers
/// under mpirun"). Built with pdem::mpi (PDEM_EXAMPLES_MPI), a driver
/// started by mpirun initialises MPI and distributes its solver over the
/// ranks (Solver::distribute, a bisection across the lattice rows); each
/// rank steps its own nodes, bitwise as the serial run. Every rank runs
/// the driver's loop: the records read global values (collective exact
/// sums), and the snapshots and sections are computed by the nodes'
/// owners and written by rank 0 (io::Recorder, io::collect_section:
/// Solver::collect), so no rank gathers the whole state for them. Rank 0
/// writes into --out and prints; the other ranks write their small outputs
/// into a private scratch directory, removed at exit, and print nothing.
/// Started without mpirun, a driver is the serial program it always was.
///
/// @code
/// int main(int argc, char** argv) {
///   pdem::examples::Ranks::init(argc, argv);   // first: MPI_Init under mpirun
///   ...
///   ranks().distribute(solver);               // after the walls are added
/// }
/// @endcode

#include <pdem/pdem.hpp>
#ifdef PDEM_EXAMPLES_MPI
#include <pdem/mpi/communicator.hpp>

#include <mpi.h>
#endif

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

namespace pdem::examples {

class Ranks {
public:
  /// Sets up the process's ranks: MPI when started by mpirun (Open MPI's
  /// OMPI_COMM_WORLD_SIZE, or PMI_SIZE, in the environment) and built with
  /// pdem::mpi; otherwise one rank. Started by mpirun on more than one rank
  /// without MPI in the build, it stops with the reason.
  static Ranks& init(int& argc, char**& argv) {
    Ranks& r = instance();
    const char* env = std::getenv("OMPI_COMM_WORLD_SIZE");
    if (!env) env = std::getenv("PMI_SIZE");
    const int launched = env ? std::atoi(env) : 1;
#ifdef PDEM_EXAMPLES_MPI
    if (launched > 1 || std::getenv("OMPI_COMM_WORLD_SIZE")) {
      MPI_Init(&argc, &argv);
      r.m_mpi = true;
      r.m_comm = std::make_unique<mpi::Communicator>(MPI_COMM_WORLD);
      r.m_rank = r.m_comm->rank();
      r.m_size = r.m_comm->size();
      std::atexit([] { instance().finish(); });
      if (r.m_rank != 0) {  // one rank speaks
        if (!std::freopen("/dev/null", "w", stdout)) std::perror("freopen");
      }
    }
#else
    (void)argc;
    (void)argv;
    if (launched > 1) {
      std::fprintf(stderr,
                   "pdem: started on %d ranks, but this driver was built without MPI: install libopenmpi-dev "
                   "openmpi-bin and configure again (PDEM_MPI=AUTO or ON), or run it without mpirun\n",
                   launched);
      std::exit(1);
    }
#endif
    return r;
  }
  static Ranks& instance() {
    static Ranks r;
    return r;
  }

  int rank() const noexcept { return m_rank; }
  int size() const noexcept { return m_size; }
  bool distributed() const noexcept { return m_size > 1; }
  /// Whether this rank writes the files that no other output depends on
  /// (VTU frames, PNG images): rank 0. The other ranks skip them, their
  /// copies would go to the scratch directory unread.
  bool writes_images() const noexcept { return m_rank == 0; }

  /// Rank 0: `prepare(out)` (pdem::examples::prepare_output_dir: creates
  /// `out` and probes it); another rank: its scratch directory for the same
  /// files (removed at exit), holding a copy of `out` when `resuming` (the
  /// checkpoint and the outputs that a resumed run cuts back and appends
  /// to). Collective: the copies are taken while no rank touches `out`
  /// (rank 0 probes it first, and cuts it back only after every copy).
  template <class Prepare>
  std::filesystem::path output_dir(const std::string& out, bool resuming, Prepare&& prepare) {
    if (m_rank == 0) {
      std::filesystem::path p = prepare(out);
      barrier();  // `out` is ready to be copied
      barrier();  // every copy is taken
      return p;
    }
    namespace fs = std::filesystem;
    m_scratch = fs::temp_directory_path() / ("pdem_rank" + std::to_string(m_rank) + "_" + std::to_string(getpid()));
    barrier();
    std::error_code ec;
    fs::create_directories(m_scratch, ec);
    if (!ec && resuming) fs::copy(out, m_scratch, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error("rank " + std::to_string(m_rank) + ": cannot prepare its scratch directory " +
                                     m_scratch.string() + " (a copy of '" + out + "'): " + ec.message());
    barrier();
    return m_scratch;
  }

  /// Distributes `s` over the ranks (no-op on one rank).
  template <class S>
  void distribute(S& s) {
#ifdef PDEM_EXAMPLES_MPI
    if (distributed()) s.distribute(parallel::rcb_across_rows(s, m_size).owner, *m_comm);
#else
    (void)s;
#endif
  }

  /// Under mpirun, at every `every`-th step (0: never): a
  /// parallel::Balancer check with options `opt` (made at the first call),
  /// which cuts the run anew (migration) when the ranks' live work drifted
  /// apart (the heaviest above 1.2 times the mean) or more nodes than
  /// after the last cut lie deeper than `opt.escape` [m] inside another
  /// rank's box, and (opt.ghost_weight > 0) the cut lowers the heaviest
  /// rank's work plus ghosts by 5 %; with `always`, every check cuts anew
  /// (Balancer::rebalance: testing). Collective; a no-op on one rank; the
  /// results do not change.
  template <class S>
  void balance(S& s, long long step, long long every, const parallel::BalanceOptions& opt, bool always = false) {
    if (!distributed() || every <= 0 || step % every != 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    if (!m_balancer) m_balancer.emplace(opt);
    const parallel::BalanceReport r = always ? m_balancer->rebalance(s) : m_balancer->check(s);
    ++m_bal.checks;
    m_bal.cuts += r.moved ? 1 : 0;
    m_bal.by_escape += r.by_escape ? 1 : 0;
    m_bal.by_drift += r.by_drift ? 1 : 0;
    m_bal.declined += r.declined ? 1 : 0;
    m_bal.nodes_moved += r.nodes_moved;
    m_bal.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  /// What balance() saw and did in this process (all 0 serially).
  struct BalanceCounts {
    long long checks = 0, cuts = 0, by_escape = 0, by_drift = 0, declined = 0, nodes_moved = 0;
    double seconds = 0.0;  ///< wall time of the checks and cuts (rank 0's)
  };
  const BalanceCounts& balance_counts() const noexcept { return m_bal; }

  /// A failure on one rank: stop them all (the others would wait forever).
  [[noreturn]] void abort(int code) {
#ifdef PDEM_EXAMPLES_MPI
    if (m_mpi) MPI_Abort(MPI_COMM_WORLD, code);
#endif
    std::exit(code);
  }

private:
  Ranks() = default;
  void barrier() {
#ifdef PDEM_EXAMPLES_MPI
    if (m_mpi) MPI_Barrier(MPI_COMM_WORLD);
#endif
  }
  void finish() {
    if (!m_scratch.empty()) {
      std::error_code ec;
      std::filesystem::remove_all(m_scratch, ec);
    }
#ifdef PDEM_EXAMPLES_MPI
    m_comm.reset();
    int done = 0;
    MPI_Finalized(&done);
    if (m_mpi && !done) MPI_Finalize();
#endif
  }
  int m_rank = 0, m_size = 1;
  bool m_mpi = false;
  std::optional<parallel::Balancer> m_balancer;
  BalanceCounts m_bal;
  std::filesystem::path m_scratch;
#ifdef PDEM_EXAMPLES_MPI
  std::unique_ptr<mpi::Communicator> m_comm;
#endif
};

/// The process's ranks (Ranks::init first).
inline Ranks& ranks() { return Ranks::instance(); }

}  // namespace pdem::examples
