// The DC disc's step distributed over MPI ranks (docs/scaling.md): each
// rank holds the whole disc, owns its part of a recursive coordinate
// bisection weighted by bond counts (parallel::rcb_across_rows), and
// evaluates the bond rows it reads. PMB in double, velocity Verlet, the
// disc of docs/model.md 5.1 (D = 50 mm, t = 25 mm) at h = D / per-D.
//
// Without --contact: no contact law; the ghosts' displacements are
// refreshed before each force evaluation with mpi::HaloExchange
// (Solver::set_owned_nodes, step_with). With --contact: the paper's scene,
// the disc with its 45-degree pre-crack between two platens
// (Hertz-Mindlin, the lower platen moving up at 0.05 m/s), distributed with
// Solver::distribute over mpi::Communicator, which also exchanges the
// contact pairs' nodes and sums the platen reactions exactly; --energy
// adds the energy account (SolverConfig::energy_account, as the paper
// drivers run: its bond ghosts carry v too, and the contact ghosts'
// forces follow each evaluation). Prints one
// line (rank 0):
//
//   pdem_mpi_step: ranks=R threads=T contact=0|1 energy=0|1 nodes=N bonds=B steps=S s_per_step=...
//     comm_s_per_step=... p2p_s_per_step=... bytes_per_step_per_rank=... rows_evaluated=... imbalance=...
//     rebalance_s=... rebalance_moved=... stripes=0|1 bond_ghosts_per_rank=...
//
// s_per_step is the slowest rank's wall time per step; comm_s_per_step the
// slowest rank's time in the exchanges and collectives (waiting included),
// p2p_s_per_step the part of it in the point-to-point exchanges of
// distribute() (--contact: the bond and contact ghosts);
// bytes_per_step_per_rank the mean bytes a rank sends per step (point to
// point; --contact adds one allgather and one allreduce a step);
// rebalance_s the slowest rank's time for one parallel::Balancer::rebalance
// after the steps (--contact on 2 ranks or more; rebalance_moved the nodes
// that changed rank); rows_evaluated the bond rows every rank evaluates together, over the
// disc's rows (1 = no row twice). --stripes deals the lattice rows to the
// ranks in turn instead of bisecting (balanced, but every row's neighbour
// rows are other ranks': nearly every node a ghost), which prices a ghost:
// the difference in s_per_step over the difference in bond_ghosts_per_rank
// (docs/scaling.md, "Session 22").
//
//   OMP_NUM_THREADS=2 build/bench/pdem_mpi_step --per-D 64 --steps 40 [--contact]
//   OMP_NUM_THREADS=1 mpirun -np 2 build/bench/pdem_mpi_step --per-D 64 --steps 40 [--contact] [--stripes]
#include <pdem/mpi/communicator.hpp>
#include <pdem/mpi/halo_exchange.hpp>
#include <pdem/pdem.hpp>

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace {

constexpr double kD = 0.05, kT = 0.025;

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr, "pdem_mpi_step: %s\nusage: pdem_mpi_step [--per-D N] [--steps S] [--contact [--energy]] [--stripes]\n", why.c_str());
  MPI_Abort(MPI_COMM_WORLD, 2);
  std::exit(2);
}

template <class S>
void run(S& s, const pdem::Scene& scene, bool contact, bool stripes, int steps, int threads) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const double lx = 2.0 * std::numbers::pi / kD;
  s.set_velocity([&](const pdem::Vec3d& X) { return pdem::Vec3d(1e-3 * std::sin(lx * X.x()), 0, 0); });

  const auto& fam = s.families();
  const std::size_t n = s.num_nodes();
  const auto& x = s.state().X.x;
  const auto& y = s.state().X.y;
  const auto& z = s.state().X.z;
  pdem::parallel::Partition part = pdem::parallel::rcb_across_rows(s, size);
  if (stripes) {  // row g to rank g mod size
    const auto rows = s.node_rows();
    if (rows.empty()) usage("--stripes needs the lattice bond loop (whole rows)");
    std::fill(part.weight.begin(), part.weight.end(), 0.0);
    for (std::size_t g = 0; g + 1 < rows.size(); ++g)
      for (auto i = rows[g]; i < rows[g + 1]; ++i) {
        const int r = int(g % std::size_t(size));
        part.owner[std::size_t(i)] = r;
        part.weight[std::size_t(r)] += double(std::max<pdem::offset_t>(1, fam.offsets[i + 1] - fam.offsets[i]));
      }
  }
  // Bond-only runs exchange the bond ghosts here (HaloExchange); contact
  // runs leave every exchange to distribute()'s Communicator.
  std::optional<pdem::mpi::HaloExchange> ex;
  const pdem::parallel::HaloPlan plan = pdem::parallel::bond_halo(fam, part.owner, size);
  if (!contact) ex.emplace(plan, rank, MPI_COMM_WORLD);
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  std::vector<std::uint8_t> own(n);
  for (std::size_t i = 0; i < n; ++i) own[i] = part.owner[i] == rank ? 1 : 0;
  if (size > 1) {
    if (contact) s.distribute(part.owner, comm);
    else s.set_owned_nodes(own);
  }
  // Rows a rank evaluates: those holding a node it owns (the lattice rows
  // are the runs of consecutive nodes one step apart along x). One pass:
  // a row ends where the next node does not continue it.
  auto continues = [&](std::size_t i) {  // node i continues node i - 1's row
    return std::abs(x[i] - x[i - 1] - scene.h()) <= 1e-9 * scene.h() && y[i] == y[i - 1] && z[i] == z[i - 1];
  };
  long rows = 0, rows_mine = 0;
  bool mine = false;
  for (std::size_t i = 0; i < n; ++i) {
    mine = mine || own[i];
    if (i + 1 == n || !continues(i + 1)) {
      ++rows;
      rows_mine += mine ? 1 : 0;
      mine = false;
    }
  }
  double comm_s = 0.0;
  auto refresh = [&] {
    if (size == 1 || contact) return;  // distribute() exchanges by itself
    const auto t0 = std::chrono::steady_clock::now();
    auto& u = s.state().u;
    ex->exchange(u.x, u.y, u.z);  // one message per neighbour
    comm_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  s.step_with(refresh);  // first evaluation outside the timing
  comm_s = 0.0;
  const double comm0 = comm.seconds(), p2p0 = comm.exchange_seconds();
  auto bytes_sent = [&] { return (ex ? ex->bytes_sent() : std::size_t(0)) + comm.bytes_sent(); };
  const std::size_t bytes0 = bytes_sent();
  MPI_Barrier(MPI_COMM_WORLD);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) s.step_with(refresh);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  comm_s += comm.seconds() - comm0;
  const double p2p_s = comm.exchange_seconds() - p2p0;
  double sec_max = 0.0, comm_max = 0.0, p2p_max = 0.0, bytes_sum = 0.0;
  const double bytes = double(bytes_sent() - bytes0);
  long rows_sum = 0;
  // One migration (distributed contact runs): the whole state gathered,
  // a new bisection at the current positions and live work, new halos.
  double rebalance_s = 0.0, rebalance_max = 0.0;
  long long moved = 0;
  if (contact && size > 1) {
    MPI_Barrier(MPI_COMM_WORLD);
    const auto r0 = std::chrono::steady_clock::now();
    moved = pdem::parallel::Balancer().rebalance(s).nodes_moved;
    rebalance_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  }
  MPI_Reduce(&rebalance_s, &rebalance_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  MPI_Reduce(&sec, &sec_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  MPI_Reduce(&comm_s, &comm_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  MPI_Reduce(&p2p_s, &p2p_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  MPI_Reduce(&bytes, &bytes_sum, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&rows_mine, &rows_sum, 1, MPI_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf(
        "pdem_mpi_step: ranks=%d threads=%d contact=%d energy=%d nodes=%zu bonds=%zu steps=%d s_per_step=%.6f "
        "comm_s_per_step=%.6f p2p_s_per_step=%.6f bytes_per_step_per_rank=%.0f rows_evaluated=%.4f "
        "imbalance=%.4f rebalance_s=%.4f rebalance_moved=%lld stripes=%d bond_ghosts_per_rank=%.0f\n",
        size, threads, contact ? 1 : 0, s.config().energy_account ? 1 : 0, n, s.num_bonds(), steps, sec_max / steps, comm_max / steps, p2p_max / steps,
        bytes_sum / steps / size, double(rows_sum) / double(rows), part.imbalance(), rebalance_max, moved,
        stripes ? 1 : 0, double(plan.total_ghosts()) / size);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int per_d = 64, steps = 40;
  bool contact = false, energy = false, stripes = false;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (k == "--contact" || k == "--energy" || k == "--stripes") {
      (k == "--contact" ? contact : k == "--energy" ? energy : stripes) = true;
      continue;
    }
    if (a + 1 >= argc) usage("missing value after " + k);
    const int v = std::atoi(argv[++a]);
    if (k == "--per-D") per_d = v;
    else if (k == "--steps") steps = v;
    else usage("unknown option " + k);
    if (v < 1) usage(k + " must be >= 1, got " + argv[a]);
  }
  const int threads = pdem::detail::max_threads();
  using Law = pdem::Pmb<double>;
  const double h = kD / per_d;
  pdem::Scene scene(h);
  scene.add_body(pdem::Cylinder({0, 0, 0}, {0, 1, 0}, 0.5 * kD, kT), pdem::Material{}, "disc");
  const pdem::Horizon hz(scene.h(), 3.0);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.dt = 1e-6;
  cfg.energy_account = energy;
  if (energy && !contact) usage("--energy needs --contact (the energy account runs under Solver::distribute)");
  const Law law = Law::from_material(4.5e6, 12.0, hz);
  if (!contact) {
    pdem::Solver<Law> s(scene, law, cfg);
    run(s, scene, false, stripes, steps, threads);
  } else {
    // The paper's 15 mm pre-crack at 45 degrees through the thickness, and
    // the platens tangent to the disc.
    const pdem::Vec3d dir(std::cos(std::numbers::pi / 4), 0, std::sin(std::numbers::pi / 4));
    scene.add_precrack(pdem::Polygon::rectangle(pdem::Vec3d::Zero(), 0.0075 * dir, pdem::Vec3d(0, 0.5 * kT + h, 0)));
    const auto& b = scene.bodies().front().bounds;
    pdem::Solver<Law, pdem::HertzMindlin<double>> s(scene, law, pdem::HertzMindlin<double>{}, cfg);
    s.add_wall(pdem::Wall{.point = pdem::Vec3d(0, 0, b.lo.z() - 0.5 * h), .normal = pdem::Vec3d(0, 0, 1),
                          .velocity = pdem::Vec3d(0, 0, 0.05), .friction = 0.5, .name = "lower"});
    s.add_wall(pdem::Wall{.point = pdem::Vec3d(0, 0, b.hi.z() + 0.5 * h), .normal = pdem::Vec3d(0, 0, -1),
                          .velocity = pdem::Vec3d::Zero(), .friction = 0.5, .name = "upper"});
    run(s, scene, true, stripes, steps, threads);
  }
  MPI_Finalize();
  return 0;
}
