// Distributed PD-DEM on 1-4 ranks (Solver::distribute over
// mpi::Communicator; docs/scaling.md). Every rank holds the whole scene
// and owns its part of a bond-weighted bisection across the lattice rows.
// Oracle: the serial run of the same scene, done on every rank.
//
// The scene: a block falls at 0.6 m/s on a second one that rests on a
// floor; a ceiling comes down at 0.2 m/s on the falling block. The impact
// breaks bonds (the strain v / c = 0.012 is six times the stretch where
// softening starts, above the critical one), the damaged nodes become
// contact candidates, the blocks touch
// across the 2-rank boundary (the cut lies in the gap between them) and
// the fragments touch each other inside each block, where the 3- and
// 4-rank cuts also run. Through all that, every owned node's displacement,
// velocity, force, angular velocity, bond histories and intact count are
// bitwise the serial run's, and so are the wall reactions and the contact
// count on every rank.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <pdem/mpi/communicator.hpp>
#include <pdem/mpi/exact_sum.hpp>
#include <pdem/pdem.hpp>

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

namespace {

using pdem::Vec3d;
using Law = pdem::BilinearSoftening<double>;
using S = pdem::Solver<Law, pdem::HertzMindlin<double>>;
constexpr double E = 4.5e6, h = 1e-3, v0 = 0.6, v_ceiling = 0.2;

S falling_blocks(bool energy = false) {
  pdem::Scene scene(h);
  pdem::Material m;
  m.E = E;
  m.restitution = 0.5;
  m.friction = 0.4;
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d(8 * h, 8 * h, 8 * h)), m, "lower");
  scene.add_body(pdem::Box(Vec3d(h, 0, 8.6 * h), Vec3d(9 * h, 8 * h, 16.6 * h)), m, "upper");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.energy_account = energy;
  const pdem::Horizon hz(h, cfg.m_ratio, cfg.partial_volume);
  const double c = pdem::micromodulus(E, hz, pdem::Calibration::lattice);
  S s(scene, Law(c, 0.002, 0.01, hz.delta()), pdem::HertzMindlin<double>{}, cfg);
  pdem::Wall floor;
  floor.normal = Vec3d(0, 0, 1);
  floor.point = Vec3d::Zero();
  floor.friction = 0.3;
  floor.name = "floor";
  s.add_wall(floor);
  pdem::Wall ceiling;
  ceiling.normal = Vec3d(0, 0, -1);
  ceiling.point = Vec3d(0, 0, 17.1 * h);
  ceiling.velocity = Vec3d(0, 0, -v_ceiling);
  ceiling.name = "ceiling";
  s.add_wall(ceiling);
  s.set_velocity([](const Vec3d& X) { return X.z() > 8.3 * h ? Vec3d(0, 0, -v0) : Vec3d::Zero(); });
  return s;
}

template <class V>
bool same(const V& a, const V& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Nodes of `rank` (every node for rank -1) whose u, v, f, angular
// velocity, intact count or bond histories differ in a bit between a and b.
long mismatches(const S& a, const S& b, const std::vector<int>& owner, int rank) {
  const auto& fam = a.families();
  const auto &sa = a.state(), &sb = b.state();
  const auto &wa = a.angular_velocity(), &wb = b.angular_velocity();
  long wrong = 0;
  for (std::size_t i = 0; i < a.num_nodes(); ++i) {
    if (rank >= 0 && owner[i] != rank) continue;
    bool ok = a.intact_bonds()[i] == b.intact_bonds()[i];
    for (int c = 0; c < 3; ++c) {
      auto cmp = [&](const auto& f, const auto& g) {
        const auto& x = c == 0 ? f.x : c == 1 ? f.y : f.z;
        const auto& y = c == 0 ? g.x : c == 1 ? g.y : g.z;
        return same(x[i], y[i]);
      };
      ok = ok && cmp(sa.u, sb.u) && cmp(sa.v, sb.v) && cmp(sa.f, sb.f) && cmp(wa, wb);
    }
    for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k)
      ok = ok && same(a.bond_history()[std::size_t(k)], b.bond_history()[std::size_t(k)]);
    wrong += ok ? 0 : 1;
  }
  return wrong;
}

std::vector<char> bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// This rank and the number of ranks of MPI_COMM_WORLD.
std::pair<int, int> world() {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return {rank, size};
}

// v summed over the ranks.
long long mpi_sum(pdem::parallel::Communicator& comm, long long v) {
  std::int64_t a[1] = {v};
  comm.allreduce_sum(a);
  return (long long)a[0];
}

// A scratch directory every rank of the job shares: made by rank 0 when
// all ranks have reached it, removed by rank 0 once all are done with it.
struct SharedDir {
  std::filesystem::path path;
  SharedDir(const std::string& name, int rank, int size)
      : path(std::filesystem::temp_directory_path() /
             (name + "_" + std::to_string(getppid()) + "_np" + std::to_string(size))),
        m_rank(rank) {
    if (rank == 0) std::filesystem::create_directories(path);
    MPI_Barrier(MPI_COMM_WORLD);
  }
  ~SharedDir() {
    MPI_Barrier(MPI_COMM_WORLD);
    if (m_rank == 0) std::filesystem::remove_all(path);
  }
  int m_rank;
};

// The serial run, step by step: both wall forces and the contact count
// after each step, to hold a distributed run's steps against.
struct Reference {
  S s = falling_blocks();
  std::vector<Vec3d> wall;
  std::vector<std::size_t> contacts;
  explicit Reference(int steps) {
    for (int k = 0; k < steps; ++k) {
      s.step();
      wall.push_back(s.wall_force(0));
      wall.push_back(s.wall_force(1));
      contacts.push_back(s.num_contacts());
    }
  }
  // Step k's differences of d (wall forces, contact count) from the serial one.
  long wrong_wall(const S& d, int k) const {
    return (same(d.wall_force(0), wall[std::size_t(2 * k)]) ? 0 : 1) +
           (same(d.wall_force(1), wall[std::size_t(2 * k + 1)]) ? 0 : 1);
  }
  long wrong_contacts(const S& d, int k) const { return d.num_contacts() == contacts[std::size_t(k)] ? 0 : 1; }
};

}  // namespace

TEST_CASE("distributed contact: owned nodes, wall reactions and contacts are bitwise the serial run's through "
          "impact fracture") {
  const auto [rank, size] = world();
  constexpr int steps = 500;

  const Reference ref(steps);
  const S& serial = ref.s;
  const auto& wall_serial = ref.wall;
  const auto& contacts_serial = ref.contacts;

  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  const auto part = pdem::parallel::rcb_across_rows(s, size);
  s.distribute(part.owner, comm);
  long wrong_wall = 0, wrong_contacts = 0;
  for (int k = 0; k < steps; ++k) {
    s.step();
    wrong_wall += ref.wrong_wall(s, k);
    wrong_contacts += ref.wrong_contacts(s, k);
  }
  CAPTURE(rank);
  CAPTURE(size);
  const auto& fam = s.families();
  const std::size_t n = s.num_nodes();
  const auto& a = s.state();
  const auto& b = serial.state();
  const auto& wa = s.angular_velocity();
  const auto& wb = serial.angular_velocity();
  long wrong = 0, wrong_hist = 0, mine = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (part.owner[i] != rank) continue;
    ++mine;
    bool ok = s.intact_bonds()[i] == serial.intact_bonds()[i];
    for (const auto* f : {&a.u, &a.v, &a.f}) {
      const auto& g = f == &a.u ? b.u : f == &a.v ? b.v : b.f;
      ok = ok && same(f->x[i], g.x[i]) && same(f->y[i], g.y[i]) && same(f->z[i], g.z[i]);
    }
    ok = ok && same(wa.x[i], wb.x[i]) && same(wa.y[i], wb.y[i]) && same(wa.z[i], wb.z[i]);
    wrong += ok ? 0 : 1;
    for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k)
      wrong_hist += same(s.bond_history()[std::size_t(k)], serial.bond_history()[std::size_t(k)]) ? 0 : 1;
  }
  CHECK(mine > 0);
  CHECK(wrong == 0);
  CHECK(wrong_hist == 0);
  CHECK(wrong_wall == 0);
  CHECK(wrong_contacts == 0);
  // The diagnostics, without a gather: the serial run's energies and counts.
  const auto da = s.diagnostics(), db = serial.diagnostics();
  CHECK(same(da.kinetic, db.kinetic));
  CHECK(same(da.rotational, db.rotational));
  CHECK(same(da.elastic, db.elastic));
  CHECK(da.broken_bonds == db.broken_bonds);
  CHECK(db.rotational > 0.0);  // fragments spin

  // What the run went through (the serial run's figures, the same on every rank).
  long broken = 0;
  for (std::size_t i = 0; i < n; ++i) broken += (fam.offsets[i + 1] - fam.offsets[i]) - serial.intact_bonds()[i];
  const auto causes = serial.contact_rebuild_causes();
  MESSAGE(broken << " of " << fam.num_bonds() << " bonds broken; " << serial.num_contact_candidates() << " candidates; "
                 << contacts_serial.back() << " contacts at the end; floor " << wall_serial[2 * steps - 2].z()
                 << " N, ceiling " << wall_serial[2 * steps - 1].z() << " N; list updates " << causes.row_updates
                 << ", rebuilds for moved nodes " << causes.moved << ", walls " << causes.wall);
  CHECK(broken > 1000);             // the impact fractured both faces
  CHECK(wall_serial[2 * steps - 2].z() < 0.0);  // the floor carries the blocks
  CHECK(wall_serial[2 * steps - 1].z() > 0.0);  // the ceiling pushes on the upper block
  CHECK(causes.row_updates > 0);  // the lists were updated row by row,
  CHECK(causes.moved > 0);        // and rebuilt in full: both kept the serial lists
  if (size > 1) {
    CHECK(s.contact_ghosts() > 0);  // pairs across ranks (on 2 ranks: between the blocks)
    CHECK(comm.bytes_sent() > 0);
  }
  if (size > 2) CHECK(s.bond_ghosts() > 0);  // the cuts run through the blocks
  // Each rank holds the serial list's pairs with a node of its own, in the
  // serial order, and no other: the list is not held whole on every rank.
  const auto [pi, pj] = s.listed_pairs();
  const auto [qi, qj] = serial.listed_pairs();
  std::vector<std::pair<int, int>> held, expected;
  for (std::size_t p = 0; p < pi.size(); ++p) held.emplace_back(pi[p], pj[p]);
  for (std::size_t p = 0; p < qi.size(); ++p)
    if (part.owner[std::size_t(qi[p])] == rank || part.owner[std::size_t(qj[p])] == rank)
      expected.emplace_back(qi[p], qj[p]);
  CHECK(held == expected);
  const long long held_all = mpi_sum(comm, (long long)held.size());
  MESSAGE("pairs listed: " << qi.size() << " serially, " << held.size() << " on this rank, " << held_all
                           << " on all " << size << " ranks");
  if (size > 1) CHECK(held_all < (long long)(size * qi.size()));
  CHECK(held_all >= (long long)qi.size());
  // After a gather every rank holds the whole list.
  s.gather_state();
  const auto [gi, gj] = s.listed_pairs();
  CHECK(std::equal(gi.begin(), gi.end(), qi.begin(), qi.end()));
  CHECK(std::equal(gj.begin(), gj.end(), qj.begin(), qj.end()));
  // The intact bonds summed exactly over the ranks are the serial count.
  pdem::parallel::ExactSum intact;
  for (std::size_t i = 0; i < n; ++i)
    if (part.owner[i] == rank) intact.add(double(s.intact_bonds()[i]));
  CHECK(pdem::mpi::allreduce(intact, MPI_COMM_WORLD) == double(long(fam.num_bonds()) - broken));
}

TEST_CASE("distributed restart: the checkpoint written on P ranks is the serial run's, and resumes on P - 1 ranks "
          "and serially bitwise as the uninterrupted run") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  CAPTURE(size);
  constexpr int k1 = 250, k2 = 500;  // the checkpoint at k1: after the impact, while the blocks fracture
  const SharedDir scratch("pdem_distributed_restart", rank, size);
  const auto& dir = scratch.path;

  S serial = falling_blocks();
  serial.run(k1);
  if (rank == 0) pdem::io::save_checkpoint(serial, dir / "serial.ckpt");
  serial.run(k2 - k1);

  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  const auto part = pdem::parallel::rcb_across_rows(s, size);
  s.distribute(part.owner, comm);
  s.run(k1);
  s.gather_state();
  if (rank == 0) pdem::io::save_checkpoint(s, dir / "distributed.ckpt");
  MPI_Barrier(MPI_COMM_WORLD);
  // The file written on P ranks is the serial run's, byte for byte.
  if (rank == 0) CHECK(bytes_of(dir / "distributed.ckpt") == bytes_of(dir / "serial.ckpt"));
  // The gather does not disturb the distributed run.
  s.run(k2 - k1);
  CHECK(mismatches(s, serial, part.owner, rank) == 0);
  CHECK(same(s.wall_force(0), serial.wall_force(0)));

  // Resumed from the P-rank file: on ranks 0 .. P-2 as one run of P - 1
  // ranks (one rank when P = 1), and serially on rank P - 1 (P > 1).
  const bool serial_resume = size > 1 && rank == size - 1;
  MPI_Comm sub;
  MPI_Comm_split(MPI_COMM_WORLD, serial_resume ? 1 : 0, rank, &sub);
  S r = falling_blocks();
  pdem::io::load_checkpoint(r, dir / "distributed.ckpt");
  CHECK(r.step_count() == k1);
  if (serial_resume) {
    r.run(k2 - k1);
    CHECK(mismatches(r, serial, part.owner, -1) == 0);
  } else {
    pdem::mpi::Communicator c(sub);
    const auto p = pdem::parallel::rcb_across_rows(r, c.size());
    r.distribute(p.owner, c);
    r.run(k2 - k1);
    CHECK(mismatches(r, serial, p.owner, c.rank()) == 0);
  }
  CHECK(same(r.wall_force(0), serial.wall_force(0)));
  CHECK(same(r.wall_force(1), serial.wall_force(1)));
  CHECK(r.num_contacts() == serial.num_contacts());
  MPI_Comm_free(&sub);
}

TEST_CASE("distributed checkpoints: io::RunCheckpoint writes rank 0's file alone, the serial state; a failed write "
          "stops every rank") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  const SharedDir scratch("pdem_distributed_run_checkpoint", rank, size);
  const auto& dir = scratch.path;
  S serial = falling_blocks();
  serial.run(200);

  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  s.distribute(pdem::parallel::rcb_across_rows(s, size).owner, comm);
  const auto mine = dir / ("ck_" + std::to_string(rank) + ".pdem");
  pdem::io::RunCheckpoint ck("mpi_test", mine, {.every_steps = 100});
  for (int k = 0; k < 250; ++k) {
    CHECK_FALSE(ck.before_step(s));
    s.step();
  }
  CHECK(ck.written() == 2);  // steps 100 and 200, on every rank's count
  MPI_Barrier(MPI_COMM_WORLD);
  CHECK(std::filesystem::exists(mine) == (rank == 0));
  S r = falling_blocks();  // rank 0's file holds the serial run's state at step 200
  pdem::io::RunCheckpoint back("mpi_test", dir / "ck_0.pdem", {}, true);
  back.resume(r);
  CHECK(r.step_count() == 200);
  CHECK(mismatches(r, serial, std::vector<int>(r.num_nodes(), 0), 0) == 0);
  // Every rank's run went on bitwise after the checkpoints' gathers to
  // rank 0: its own nodes at step 250 are the serial run's.
  serial.run(50);
  const std::vector<int> owner(s.node_owner().begin(), s.node_owner().end());
  CHECK(mismatches(s, serial, owner, rank) == 0);
  // A gather to rank 0 (the checkpoints'): rank 0 then holds the serial
  // run's whole state; the other ranks only send, their copies unchanged.
  const std::vector<double> before(s.state().v.x.begin(), s.state().v.x.end());
  s.gather_state(true, 0);
  if (rank == 0) CHECK(mismatches(s, serial, owner, -1) == 0);
  else CHECK(std::memcmp(before.data(), s.state().v.x.data(), before.size() * sizeof(double)) == 0);
  CHECK_THROWS_AS(s.gather_state(true, size), pdem::InvalidArgument);

  // Rank 0 cannot write (its directory is missing): every rank throws.
  const auto bad = rank == 0 ? dir / "missing" / "ck.pdem" : dir / ("ck_bad_" + std::to_string(rank) + ".pdem");
  pdem::io::RunCheckpoint ck2("mpi_test", bad, {.every_steps = 1});
  s.step();
  CHECK_THROWS_AS(ck2.before_step(s), pdem::IoError);
  CHECK_FALSE(std::filesystem::exists(bad));
  int one = 1, all = 0;  // and the ranks are still in step
  MPI_Allreduce(&one, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  CHECK(all == size);
}

TEST_CASE("distributed energy account: every term is bitwise the serial run's through impact fracture") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  CAPTURE(size);
  constexpr int steps = 500, every = 50;
  S serial = falling_blocks(true);
  std::vector<std::vector<double>> want;
  for (int k = 1; k <= steps; ++k) {
    serial.step();
    if (k % every == 0) want.push_back(serial.energy_account().values());
  }
  S s = falling_blocks(true);
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  const auto part = pdem::parallel::rcb_across_rows(s, size);
  s.distribute(part.owner, comm);
  long wrong = 0;
  for (int k = 1; k <= steps; ++k) {
    s.step();
    if (k % every != 0) continue;
    const std::vector<double> got = s.energy_account().values();  // collective
    const auto& w = want[std::size_t(k / every - 1)];
    wrong += got.size() == w.size() && std::memcmp(got.data(), w.data(), w.size() * sizeof(double)) == 0 ? 0 : 1;
  }
  CHECK(wrong == 0);
  CHECK(mismatches(s, serial, part.owner, rank) == 0);
  // What the account went through: the impact's kinetic energy went into
  // bonds, damage and contact dissipation, and the balance closes.
  const pdem::EnergyAccount e = serial.energy_account();
  MESSAGE("serial account at step " << steps << ": stored " << e.stored() << " J of " << e.stored_initial
                                    << " J at the start, damage " << e.bond_damage << " J, contact damping "
                                    << e.contact_normal_damping + e.contact_tangential_damping << " J, friction "
                                    << e.friction << " J, work in " << e.work_in() << " J, residual " << e.residual()
                                    << " J");
  CHECK(e.bond_damage > 0.0);
  CHECK(e.contact_normal_damping > 0.0);
  CHECK(std::abs(e.residual()) < 0.05 * (e.stored_initial + std::abs(e.work_in())));
}

TEST_CASE("migration: nodes that change rank mid-run, while they touch, take their bonds, damage and contact "
          "history along; the run stays bitwise the serial one") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  CAPTURE(size);
  constexpr int steps = 500;
  const Reference ref(steps);
  const S& serial = ref.s;

  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  s.distribute(pdem::parallel::rcb_across_rows(s, size).owner, comm);
  const std::size_t n = s.num_nodes();
  // Touching contacts (pair rows and wall entries) of nodes whose rank
  // differs between `a` and `b` (the state gathered, so every rank counts all).
  auto touching_moved = [&](std::span<const int> a, const std::vector<int>& b) {
    long c = 0;
    for (std::size_t r = 0; r < s.num_contact_rows(); ++r) {
      const std::size_t i = s.contact_row_key(r) % n;
      if (a[i] != b[i]) s.visit_contact_row(r, [&](auto&&...) { ++c; });
    }
    return c;
  };
  // The lattice rows dealt to the ranks in turn: every row's neighbour
  // rows are on other ranks, the worst halo there is.
  auto stripes = [&] {
    const auto rows = s.node_rows();
    std::vector<int> o(n);
    for (std::size_t g = 0; g + 1 < rows.size(); ++g)
      for (auto i = rows[g]; i < rows[g + 1]; ++i) o[std::size_t(i)] = int(g % std::size_t(size));
    return o;
  };
  pdem::parallel::Balancer balance({.max_imbalance = 1.0, .escape = 0.5 * h});
  long wrong_wall = 0, wrong_contacts = 0, moved_nodes = 0, moved_touching = 0, cuts = 0, escaped = 0;
  for (int k = 0; k < steps; ++k) {
    if (k == 150 || k == 350) {  // after the impact: the blocks touch and fracture
      const std::vector<int> to = stripes();
      s.gather_state();
      const std::vector<int> from(s.node_owner().begin(), s.node_owner().end());
      moved_touching += touching_moved(from, to);
      for (std::size_t i = 0; i < n; ++i) moved_nodes += from[i] != to[i] ? 1 : 0;
      s.redistribute(to);
    }
    if (k == 250) {  // back to a bisection, at the current positions and live work
      const std::vector<int> from(s.node_owner().begin(), s.node_owner().end());
      const pdem::parallel::BalanceReport r = balance.rebalance(s);
      moved_touching += touching_moved(s.node_owner(), from);
      moved_nodes += r.nodes_moved;
      if (rank == 0) MESSAGE("work imbalance: stripes " << r.imbalance << ", bisection " << r.imbalance_after);
    }
    if (k > 400 && k % 20 == 0) {  // the balancer's own decisions
      const pdem::parallel::BalanceReport r = balance.check(s);
      cuts += r.moved ? 1 : 0;
      escaped += r.escaped;
    }
    s.step();
    wrong_wall += ref.wrong_wall(s, k);
    wrong_contacts += ref.wrong_contacts(s, k);
  }
  MESSAGE("on " << size << " ranks: " << moved_nodes << " node moves, " << moved_touching
                << " touching contacts moved with their nodes; the balancer's checks cut " << cuts
                << " times (escaped nodes seen " << escaped << ")");
  const std::vector<int> owner(s.node_owner().begin(), s.node_owner().end());
  CHECK(mismatches(s, serial, owner, rank) == 0);
  CHECK(wrong_wall == 0);
  CHECK(wrong_contacts == 0);
  if (size > 1) {
    CHECK(moved_nodes > 0);
    CHECK(moved_touching > 0);  // pair and wall histories moved while in use
  }
  // A serial run has nothing to balance.
  S one = falling_blocks();
  CHECK_THROWS_AS(balance.check(one), pdem::InvalidArgument);
  CHECK_THROWS_AS(one.redistribute(owner), pdem::InvalidArgument);
  CHECK_THROWS_AS(pdem::parallel::Balancer({.max_imbalance = 0.9}), pdem::InvalidArgument);
}

TEST_CASE("balancer: parts that move as a whole do not cut; nodes moved into another rank's box do, and the cut "
          "made from the ranks' own rows is rcb_live's of the whole state") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  CAPTURE(size);
  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  s.distribute(pdem::parallel::rcb_across_rows(s, size).owner, comm);
  // `balance` cuts whenever a trigger fires; `priced` (the default
  // ghost_weight) only when the cut lowers the heaviest rank's work plus ghosts.
  pdem::parallel::Balancer balance({.max_imbalance = 1.2, .escape = 0.5 * h, .ghost_weight = 0.0});
  pdem::parallel::Balancer priced({.max_imbalance = 1.2, .escape = 0.5 * h});
  CHECK(priced.options().ghost_weight > 0.0);
  const pdem::parallel::BalanceReport first = balance.check(s);  // records the baseline
  CHECK_FALSE(first.moved);
  CHECK(first.escaped == 0);  // the bisection's boxes do not overlap
  CHECK_FALSE(priced.check(s).moved);
  auto& st = s.state();
  const std::size_t n = s.num_nodes();
  // Every node 20 h up and 5 h aside, on every rank alike: each rank's
  // box goes with its nodes, nobody enters another's (the trigger before
  // session 21, a node 0.5 h outside its rank's box at the last cut, cut here).
  for (std::size_t i = 0; i < n; ++i) st.u.z[i] += 20 * h, st.u.y[i] += 5 * h;
  const pdem::parallel::BalanceReport still = balance.check(s);
  CHECK(still.escaped == 0);
  CHECK_FALSE(still.by_escape);
  CHECK_FALSE(still.by_drift);
  CHECK_FALSE(still.moved);
  CHECK_FALSE(priced.check(s).moved);
  // The upper block brought down into the lower one's place.
  for (std::size_t i = 0; i < n; ++i)
    if (st.X.z[i] > 8.3 * h) st.u.z[i] -= 8.6 * h;
  const std::vector<int> before(s.node_owner().begin(), s.node_owner().end());
  // Priced: on 2 ranks each block is one rank's, with no bond across
  // ranks and no touching contact (the touching contacts are the last
  // evaluation's: the move took no step), and the work is balanced; the
  // new cut splits both blocks' rows. It cannot pay, and is declined.
  const pdem::parallel::BalanceReport no = priced.check(s);
  if (rank == 0) MESSAGE("on " << size << " ranks, priced: modelled cost " << no.cost << " now, " << no.cost_after
                                << " cut; declined " << no.declined);
  CHECK(no.by_escape == (size > 1));
  if (no.by_escape) CHECK(no.moved != no.declined);
  if (no.declined) CHECK_FALSE(no.cost_after < 0.95 * no.cost);
  if (size == 2) CHECK(no.declined);
  if (!no.moved) CHECK(std::vector<int>(s.node_owner().begin(), s.node_owner().end()) == before);
  // A declined cut is the new baseline: the same state does not ask again.
  if (no.declined) CHECK_FALSE(priced.check(s).by_escape);
  if (no.moved) s.redistribute(before);  // back, for `balance`'s turn
  const pdem::parallel::BalanceReport in = balance.check(s);
  if (rank == 0) MESSAGE("on " << size << " ranks: " << in.escaped << " nodes inside another rank's box, "
                                << in.nodes_moved << " moved by the cut");
  if (size > 1) {
    CHECK(in.escaped > 0);
    CHECK(in.by_escape);
    CHECK(in.moved);
  } else {
    CHECK(in.escaped == 0);
    CHECK_FALSE(in.moved);
  }
  long changed = 0;
  for (std::size_t i = 0; i < n; ++i) changed += before[i] != s.node_owner()[i] ? 1 : 0;
  CHECK(changed == in.nodes_moved);
  // The cut from the owners' rows is the one of the whole state, on every rank.
  s.gather_state();
  const pdem::parallel::Partition whole = pdem::parallel::rcb_live(s, size, balance.options().contact_weight);
  CHECK(whole.owner == std::vector<int>(s.node_owner().begin(), s.node_owner().end()));
  CHECK(in.imbalance_after == whole.imbalance());
  // What the cut left inside others' boxes is the new baseline: no trigger.
  const pdem::parallel::BalanceReport after = balance.check(s);
  CHECK(after.escaped_at_cut == after.escaped);
  CHECK_FALSE(after.by_escape);
  CHECK_FALSE(after.moved);
  if (size == 1) return;
  // Priced, a cut that pays: the rows dealt in turn, two of every size + 1
  // to rank 0 (work 2 size / (size + 1) times the mean, and every row's
  // neighbour rows on other ranks, the worst halo there is). The
  // bisection is better balanced and has fewer ghosts: it is made, and
  // the solver's own bond ghosts (its halo plan) drop.
  const auto rows = s.node_rows();
  std::vector<int> dealt(n);
  for (std::size_t g = 0; g + 1 < rows.size(); ++g) {
    const std::size_t t = g % std::size_t(size + 1);
    for (auto i = rows[g]; i < rows[g + 1]; ++i) dealt[std::size_t(i)] = t < 2 ? 0 : int(t - 1);
  }
  s.redistribute(dealt);
  const long long ghosts_dealt = mpi_sum(comm, (long long)s.bond_ghosts());
  const pdem::parallel::BalanceReport pays = priced.check(s);
  const long long ghosts_cut = mpi_sum(comm, (long long)s.bond_ghosts());
  if (rank == 0) MESSAGE("on " << size << " ranks, priced, rows dealt in turn: imbalance " << pays.imbalance << " -> "
                                << pays.imbalance_after << ", modelled cost " << pays.cost << " -> " << pays.cost_after
                                << ", bond ghosts " << ghosts_dealt << " -> " << ghosts_cut);
  CHECK(pays.by_drift);
  CHECK_FALSE(pays.declined);
  CHECK(pays.moved);
  CHECK(pays.cost_after < 0.95 * pays.cost);
  CHECK(ghosts_cut < ghosts_dealt);
}

TEST_CASE("balancer: with ghost_weight g a triggered cut is made only if it lowers the heaviest rank's work + g "
          "ghosts by 5 %, with the ghosts of the solver's own halo plans") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  CAPTURE(size);
  if (size != 2) return;  // the two layouts below are made for 2 ranks
  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  s.distribute(pdem::parallel::rcb_across_rows(s, size).owner, comm);
  auto& st = s.state();
  const std::size_t n = s.num_nodes();
  // The upper block brought down into the lower one's place (no step:
  // no touching contact, the ghosts are the bond rows' alone).
  double z_low = 1e9;  // the upper block's lowest layer
  for (std::size_t i = 0; i < n; ++i)
    if (st.X.z[i] > 8.3 * h) st.u.z[i] -= 8.6 * h, z_low = std::min(z_low, double(st.X.z[i]));
  // Each block one rank's: balanced, no bond across ranks. Layered: the
  // upper block's lowest layer goes to the lower block's rank, with a
  // plane of bonds across ranks, work 9 : 7.
  std::vector<int> blocks(n), layered(n);
  for (std::size_t i = 0; i < n; ++i) {
    blocks[i] = st.X.z[i] > 8.3 * h ? 1 : 0;
    layered[i] = st.X.z[i] > z_low + 0.5 * h ? 1 : 0;
  }
  const double cw = pdem::parallel::BalanceOptions{}.contact_weight;
  // Work and bond ghosts per rank, from the whole state and the solver's halo plan.
  auto measure = [&](const std::vector<int>& owner, std::vector<double>& work, std::vector<double>& ghosts) {
    s.redistribute(owner);
    s.gather_state();
    const std::vector<double> w = pdem::parallel::detail::live_work(s, cw);
    work.assign(2, 0.0);
    for (std::size_t i = 0; i < n; ++i) work[std::size_t(owner[i])] += w[i];
    ghosts.assign(2, 0.0);
    for (int q = 0; q < 2; ++q)
      ghosts[std::size_t(q)] = double(mpi_sum(comm, q == rank ? (long long)s.bond_ghosts() : 0));
  };
  std::vector<double> wl, gl, wc, gc, wb, gb;
  measure(layered, wl, gl);
  s.gather_state();
  const pdem::parallel::Partition cut = pdem::parallel::rcb_live(s, size, cw);  // what the balancer will cut
  measure(cut.owner, wc, gc);
  measure(blocks, wb, gb);
  CHECK(gb[0] + gb[1] == 0.0);
  CHECK(gc[0] + gc[1] > gl[0] + gl[1]);  // the balanced cut splits both blocks
  auto cost = [](const std::vector<double>& w, const std::vector<double>& g, double gw) {
    return std::max(w[0] + gw * g[0], w[1] + gw * g[1]) * 2.0 / (w[0] + w[1]);
  };
  int made = 0, declined = 0;
  for (double gw : {0.5, 2.0, 5.0, 10.0, 20.0, 40.0, 80.0}) {
    CAPTURE(gw);
    const bool pays = cost(wc, gc, gw) < 0.95 * cost(wl, gl, gw);
    pdem::parallel::Balancer b({.max_imbalance = 1.0, .ghost_weight = gw});
    s.redistribute(blocks);
    CHECK_FALSE(b.check(s).moved);  // records the baseline: balanced
    s.redistribute(layered);
    const pdem::parallel::BalanceReport r = b.check(s);
    CHECK(r.by_drift);
    CHECK(r.cost == doctest::Approx(cost(wl, gl, gw)).epsilon(1e-9));
    CHECK(r.cost_after == doctest::Approx(cost(wc, gc, gw)).epsilon(1e-9));
    CHECK(r.moved == pays);
    CHECK(r.declined == !pays);
    if (r.moved) CHECK(std::vector<int>(s.node_owner().begin(), s.node_owner().end()) == cut.owner);
    made += r.moved ? 1 : 0;
    declined += r.declined ? 1 : 0;
  }
  if (rank == 0)
    MESSAGE("work 9 : 7 with " << gl[0] << " + " << gl[1] << " bond ghosts against balanced with " << gc[0] << " + "
                               << gc[1] << ": " << made << " weights cut, " << declined << " declined");
  CHECK(made > 0);
  CHECK(declined > 0);
  CHECK_THROWS_AS(pdem::parallel::Balancer({.ghost_weight = -1.0}), pdem::InvalidArgument);
}

TEST_CASE("VTU pieces: each rank writes its own nodes, bitwise the serial run's VTU of those nodes, and rank 0 "
          "the .pvtu that joins them") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  CAPTURE(size);
  constexpr int steps = 300;  // after the impact: damage, contacts, stress at the rank boundaries
  const SharedDir scratch("pdem_vtu_pieces", rank, size);
  const auto& dir = scratch.path;
  const Reference ref(steps);
  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  s.distribute(pdem::parallel::rcb_across_rows(s, size).owner, comm);
  s.run(steps);
  pdem::io::Recorder<S> rec(s, dir, "blocks", false, pdem::io::VtuLayout::pieces);
  rec.record();
  const auto written = rec.snapshot();
  // The serial run's VTU of this rank's nodes, in their order.
  std::vector<pdem::index_t> mine;
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    if (s.node_owner()[i] == rank) mine.push_back(pdem::index_t(i));
  pdem::io::Recorder<S> oracle(ref.s, dir / ("serial_" + std::to_string(rank)), "serial");
  const auto want = dir / ("serial_" + std::to_string(rank)) / "piece.vtu";
  oracle.write_nodes(want, &mine);
  char stem[64];
  std::snprintf(stem, sizeof stem, "blocks_%09d", steps);
  const auto piece = dir / (std::string(stem) + "_" + std::to_string(rank) + ".vtu");
  CHECK(std::filesystem::exists(piece));
  CHECK(bytes_of(piece) == bytes_of(want));
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) {
    CHECK(written == dir / (std::string(stem) + ".pvtu"));
    const std::vector<char> b = bytes_of(written);
    const std::string index(b.begin(), b.end());
    for (int q = 0; q < size; ++q)
      CHECK(index.find("<Piece Source=\"" + std::string(stem) + "_" + std::to_string(q) + ".vtu\"/>") !=
            std::string::npos);
    for (const char* f : {"damage", "displacement", "velocity", "stress", "gid", "contact_force", "radius"})
      CHECK(index.find("Name=\"" + std::string(f) + "\"") != std::string::npos);
    const std::vector<char> p = bytes_of(dir / "blocks.pvd");
    CHECK(std::string(p.begin(), p.end()).find(std::string(stem) + ".pvtu") != std::string::npos);
    CHECK(std::filesystem::exists(dir / "blocks.csv"));  // written by rank 0 alone
  }
}

TEST_CASE("outputs by the owners: a whole VTU frame and sections written by rank 0 without gather_state are the "
          "serial run's, byte for byte") {
  const auto [rank, size] = world();
  CAPTURE(rank);
  CAPTURE(size);
  constexpr int steps = 300;  // after the impact: damage, softening, contacts, stress at the rank boundaries
  const SharedDir scratch("pdem_vtu_whole", rank, size);
  const auto& dir = scratch.path;
  const Reference ref(steps);
  S s = falling_blocks();
  pdem::mpi::Communicator comm(MPI_COMM_WORLD);
  s.distribute(pdem::parallel::rcb_across_rows(s, size).owner, comm);
  s.run(steps);
  // Every rank's copy of the others' nodes is stale here: no gather_state.
  pdem::io::Recorder<S> rec(s, dir / "dist", "blocks");
  rec.record();
  const auto written = rec.snapshot("frame");
  pdem::io::Recorder<S> oracle(ref.s, dir / ("serial_" + std::to_string(rank)), "serial");
  const auto want = dir / ("serial_" + std::to_string(rank)) / "whole.vtu";
  oracle.write_nodes(want, nullptr);
  CHECK(written == dir / "dist" / "blocks_frame.vtu");
  MPI_Barrier(MPI_COMM_WORLD);
  if (rank == 0) {
    CHECK(bytes_of(written) == bytes_of(want));
    const std::vector<char> p = bytes_of(dir / "dist" / "blocks.pvd");
    CHECK(std::string(p.begin(), p.end()).find("blocks_frame.vtu") != std::string::npos);
    std::size_t files = 0;  // rank 0's alone: the VTU, the PVD, the CSV
    for (const auto& e : std::filesystem::directory_iterator(dir / "dist")) files += e.is_regular_file() ? 1 : 0;
    CHECK(files == 3);
  }

  // Sections of the mid-plane layer, one value per node, by the owners.
  const auto layer = pdem::io::mid_plane_nodes(s, 4 * h);
  const pdem::io::Window win{-h, 10 * h, -h, 18 * h};
  auto damage = [](const S& x) { return [&x](auto l) { return x.damage(l); }; };
  auto sxz = [](const S& x) { return [&x](auto l) { return x.stress(l)[5]; }; };
  auto soft = [](const S& x) { return [&x](auto l) { return pdem::observe::mean_bond_damage(x, l); }; };
  const auto sig = ref.s.stress();
  const pdem::io::Section want_sec[3] = {pdem::io::take_section(ref.s, layer, ref.s.damage(), win),
                                         pdem::io::take_section(ref.s, layer, sig[5], win),
                                         pdem::io::take_section(ref.s, layer, pdem::observe::mean_bond_damage(ref.s), win)};
  const pdem::io::Section got[3] = {pdem::io::collect_section(s, layer, damage(s), win),
                                    pdem::io::collect_section(s, layer, sxz(s), win),
                                    pdem::io::collect_section(s, layer, soft(s), win)};
  // Serially collect_section is take_section.
  CHECK(pdem::io::collect_section(ref.s, layer, damage(ref.s), win).value == want_sec[0].value);
  double softened = 0.0;
  for (double d : want_sec[2].value) softened = std::max(softened, d);
  CHECK(softened > 0.0);  // the layer has softened bonds: the sections hold more than zeros
  for (int c = 0; c < 3; ++c) {
    CAPTURE(c);
    if (rank == 0) {
      CHECK(got[c].x.size() == layer.size() - want_sec[c].outside);
      CHECK(std::memcmp(got[c].x.data(), want_sec[c].x.data(), got[c].x.size() * sizeof(double)) == 0);
      CHECK(std::memcmp(got[c].z.data(), want_sec[c].z.data(), got[c].z.size() * sizeof(double)) == 0);
      CHECK(got[c].value.size() == want_sec[c].value.size());
      CHECK(std::memcmp(got[c].value.data(), want_sec[c].value.data(), got[c].value.size() * sizeof(double)) == 0);
      CHECK(got[c].y == want_sec[c].y);
    } else {
      CHECK(got[c].x.empty());
    }
  }

  // A fill that writes the wrong number of values stops every rank alike.
  const std::vector<pdem::index_t> all = {0, 1, pdem::index_t(s.num_nodes() - 1)};
  CHECK_THROWS_AS(s.collect(all, 2, [](std::span<const pdem::index_t> mine, std::vector<double>& out) {
    for (std::size_t k = 0; k < mine.size(); ++k) out.push_back(1.0);
  }), pdem::InvalidArgument);
  CHECK_THROWS_AS(s.collect(std::vector<pdem::index_t>{pdem::index_t(s.num_nodes())}, 1,
                            [](std::span<const pdem::index_t>, std::vector<double>&) {}),
                  pdem::InvalidArgument);
  // The table is the list's order, duplicates included.
  const std::vector<pdem::index_t> list = {pdem::index_t(s.num_nodes() - 1), 0, pdem::index_t(s.num_nodes() - 1)};
  const auto t = s.collect(list, 1, [&](std::span<const pdem::index_t> mine, std::vector<double>& out) {
    for (pdem::index_t i : mine) out.push_back(double(s.state().gid[std::size_t(i)]));
  });
  if (rank == 0) CHECK(t == std::vector<double>{double(s.num_nodes() - 1), 0.0, double(s.num_nodes() - 1)});
  else CHECK(t.empty());
}

#include "mpi_doctest_main.hpp"
