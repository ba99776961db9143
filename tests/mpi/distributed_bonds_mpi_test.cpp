// Distributed bond forces on 1-4 ranks (Solver::set_owned_nodes with
// mpi::HaloExchange; docs/scaling.md): every rank holds the whole notched
// bar, owns its part of a recursive coordinate bisection weighted by bond
// counts (parallel::rcb_across_rows), evaluates only the bond rows it reads, and refreshes its ghosts'
// displacements before each force evaluation (Solver::step_with). Oracle:
// the serial run of the same scene, done on every rank. While the bar is
// pulled apart and the crack runs from the notch through the bar, every
// owned node's displacement, velocity, force, bond histories and intact
// count are bitwise the serial run's, and the global count of intact bonds
// (an exact sum over the ranks) is the serial count. On 2 ranks the cut
// lies on the notch's plane, so the crack runs along the rank boundary.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <pdem/mpi/communicator.hpp>
#include <pdem/mpi/exact_sum.hpp>
#include <pdem/mpi/halo_exchange.hpp>
#include <pdem/pdem.hpp>

#include <mpi.h>

#include <cstring>
#include <string>
#include <vector>

namespace {

using pdem::Vec3d;
constexpr double E = 4.5e6, h = 1e-3, L = 16 * h;

// A bar 8 x 8 x 16 h cut half-way through from one side at z = 8 h,
// pulled apart from both ends. The lattice's rows run along x, across the
// bar, so a cut of the bar's length leaves every row on one rank: each
// rank then evaluates its own rows only and needs its ghosts.
template <class Law>
pdem::Solver<Law> pulled_bar() {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d(8 * h, 8 * h, L)), pdem::Material{}, "bar");
  scene.add_precrack(pdem::Polygon::rectangle(Vec3d(4 * h, 0, 8 * h), Vec3d(5 * h, 0, 0), Vec3d(0, 4 * h, 0)));
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.energy_account = false;  // not distributed yet
  const pdem::Horizon hz(h, cfg.m_ratio, cfg.partial_volume);
  const double c = pdem::micromodulus(E, hz, pdem::Calibration::lattice);
  Law law = [&] {
    if constexpr (std::is_same_v<Law, pdem::Pmb<double>>) return Law(c, 0.004, hz.delta());
    else return Law(c, 0.002, 0.01, hz.delta());
  }();
  pdem::Solver<Law> s(scene, law, cfg);
  const double v = 0.05;
  s.prescribe_velocity(s.select([](const Vec3d& X) { return X.z() < 2 * h; }), Vec3d(0, 0, -v), pdem::dof_z);
  s.prescribe_velocity(s.select([](const Vec3d& X) { return X.z() > L - 2 * h; }), Vec3d(0, 0, v), pdem::dof_z);
  s.set_velocity([&](const Vec3d& X) { return Vec3d(0, 0, v * (X.z() - 0.5 * L) / (0.5 * L)); });
  return s;
}

template <class V>
bool same(const V& a, const V& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

TEST_CASE_TEMPLATE("distributed bonds: the owned nodes are bitwise the serial run through fracture, the crack on a "
                   "rank boundary",
                   Law, pdem::Pmb<double>, pdem::BilinearSoftening<double>) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  constexpr int steps = 400;

  auto serial = pulled_bar<Law>();
  serial.run(steps);

  auto s = pulled_bar<Law>();
  const auto& fam = s.families();
  const std::size_t n = s.num_nodes();
  const auto part = pdem::parallel::rcb_across_rows(s, size);
  const auto& z = s.state().X.z;
  const auto plan = pdem::parallel::bond_halo(fam, part.owner, size);
  pdem::mpi::HaloExchange ex(plan, rank, MPI_COMM_WORLD);
  std::vector<std::uint8_t> own(n);
  for (std::size_t i = 0; i < n; ++i) own[i] = part.owner[i] == rank ? 1 : 0;
  s.set_owned_nodes(own);
  auto refresh = [&] {
    auto& u = s.state().u;
    ex.exchange(u.x, u.y, u.z);
  };
  for (int k = 0; k < steps; ++k) s.step_with(refresh);

  if (size == 2) {  // the cut is the notch's plane z = 8 h
    for (std::size_t i = 0; i < n; ++i) CHECK((z[i] < 8 * h) == (part.owner[i] == part.owner[0]));
  }
  const auto& a = s.state();
  const auto& b = serial.state();
  long wrong = 0, wrong_hist = 0, mine = 0;
  pdem::parallel::ExactSum intact;
  for (std::size_t i = 0; i < n; ++i) {
    if (!own[i]) continue;
    ++mine;
    const bool ok = same(a.u.x[i], b.u.x[i]) && same(a.u.y[i], b.u.y[i]) && same(a.u.z[i], b.u.z[i]) &&
                    same(a.v.x[i], b.v.x[i]) && same(a.v.y[i], b.v.y[i]) && same(a.v.z[i], b.v.z[i]) &&
                    same(a.f.x[i], b.f.x[i]) && same(a.f.y[i], b.f.y[i]) && same(a.f.z[i], b.f.z[i]) &&
                    s.intact_bonds()[i] == serial.intact_bonds()[i];
    wrong += ok ? 0 : 1;
    for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k)
      wrong_hist += same(s.bond_history()[std::size_t(k)], serial.bond_history()[std::size_t(k)]) ? 0 : 1;
    intact.add(double(s.intact_bonds()[i]));
  }
  CAPTURE(rank);
  CAPTURE(size);
  CHECK(mine > 0);
  CHECK(wrong == 0);
  CHECK(wrong_hist == 0);
  long serial_intact = 0, broken = 0;
  for (std::size_t i = 0; i < n; ++i) serial_intact += serial.intact_bonds()[i];
  broken = long(fam.num_bonds()) - serial_intact;
  long cross = 0, cross_broken = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k) {
      const std::size_t j = std::size_t(fam.neighbors[std::size_t(k)]);
      if (!(z[i] < 8 * h && z[j] > 8 * h)) continue;
      ++cross;
      cross_broken += Law::is_broken(serial.bond_history()[std::size_t(k)]) ? 1 : 0;
    }
  MESSAGE(broken << " of " << fam.num_bonds() << " bonds broken in the serial run, " << cross_broken << " of the "
                 << cross << " across z = 8 h");
  // Through fracture: the crack from the notch crossed the bar's section at
  // z = 8 h (on 2 ranks, the rank boundary); a quarter of it is the notch.
  CHECK(cross_broken > 0.95 * double(cross));
  CHECK(broken > cross_broken);
  CHECK(pdem::mpi::allreduce(intact, MPI_COMM_WORLD) == double(serial_intact));
  if (size > 1) CHECK(ex.bytes_sent() > 0);
}

// A run that diverges on one rank stops on every rank (no rank waits for
// the others forever), and names the node the serial run names: a slab of
// nodes across the middle of the bar (on 2 ranks, across the rank
// boundary) is shot at 100 times the watchdog's speed limit.
TEST_CASE("distributed divergence: every rank stops at the serial run's step, naming its node") {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  auto shoot = [](pdem::Solver<pdem::Pmb<double>>& s) {
    const double v = 100.0 * 0.5 * h / s.dt();  // the watchdog's limit: half a spacing a step
    s.set_velocity([&](const Vec3d& X) { return std::abs(X.z() - 8 * h) < 1.5 * h ? Vec3d(v, 0, 0) : Vec3d::Zero(); });
  };
  auto serial = pulled_bar<pdem::Pmb<double>>();
  shoot(serial);
  long long serial_step = -1, serial_node = -1;
  try {
    serial.run(5);
  } catch (const pdem::NonFiniteError& e) {
    serial_step = e.step(), serial_node = e.node();
  }
  REQUIRE(serial_step == 1);

  auto s = pulled_bar<pdem::Pmb<double>>();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  const auto owner = pdem::parallel::rcb_across_rows(s, size).owner;
  s.distribute(owner, comm);
  shoot(s);
  long long step = -1, node = -1;
  std::string what;
  try {
    s.run(5);
  } catch (const pdem::NonFiniteError& e) {
    step = e.step(), node = e.node(), what = e.what();
  }
  CAPTURE(rank);
  CAPTURE(what);
  CHECK(step == serial_step);
  CHECK(node == serial_node);
  const bool owns = owner[std::size_t(serial_node)] == rank;  // global ids are the serial indices
  CHECK((what.find("above the watchdog limit") != std::string::npos) == owns);
  if (!owns) CHECK(what.find("diverged on rank " + std::to_string(owner[std::size_t(serial_node)])) != std::string::npos);
  // The ranks are still in step: a collective after the throw completes.
  int one = 1, all = 0;
  MPI_Allreduce(&one, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  CHECK(all == size);
}

// What set_owned_nodes refuses is tested serially (tests/stability/refusal_test.cpp).

#include "mpi_doctest_main.hpp"
