// Contact detection and the contact stage of the solver (docs/model.md 3):
// who may touch, conservation, determinism, history across rebuilds, force
// transmission between bodies, and the contact time step.

#include "contact_helpers.hpp"
#include "../thread_count.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace pdem;
using namespace pdem::test;

namespace {

Material soft(double restitution = 0.5, double friction = 0.5) {
  Material m;
  m.E = 1e7;
  m.nu = 0.25;
  m.rho = 2000.0;
  m.restitution = restitution;
  m.friction = friction;
  return m;
}

// Breaks both directed bonds between nodes a and b.
template <class S>
void break_pair(S& s, index_t a, index_t b) {
  const Families& f = s.families();
  for (auto [i, j] : {std::pair{a, b}, std::pair{b, a}}) {
    const auto row = f.row(std::size_t(i));
    const auto it = std::lower_bound(row.begin(), row.end(), j);
    REQUIRE(it != row.end());
    REQUIRE(*it == j);
    s.bond_history()[std::size_t(f.offsets[std::size_t(i)] + (it - row.begin()))] = S::law_type::broken_history();
  }
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
template <class T>
bool same_bits(const Field3<T>& a, const Field3<T>& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

index_t node_at(const DemSolver& s, const Vec3d& p) {
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    if ((s.state().X.get(i) - p).norm() < 1e-3 * s.h()) return index_t(i);
  FAIL("no node at " << p.transpose());
  return -1;
}

// A cube of n^3 nodes, every bond broken: a DEM packing of touching spheres,
// with random velocities (fixed seed) and a floor.
DemSolver packing(int n, double h, bool filter = true) {
  Scene scene(h);
  scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(n * h)), soft(0.5, 0.4), "packing");
  SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = {0, 0, -9.81};
  cfg.contact.filter_candidates = filter;
  DemSolver s(scene, unbreakable(1e7, h), cfg);
  for (auto& d : s.bond_history()) d = Law::broken_history();
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (std::size_t i = 0; i < s.num_nodes(); ++i) s.state().v.set(i, Vec3d(u(rng), u(rng), u(rng)));
  s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = 0.3, .name = "floor"});
  s.set_time_step(0.5 * s.stable_dt());
  return s;
}

// A cube of n h (corner at (0, 0, z0)) under gravity with 30 % of the bonds
// of its half x < n h / 2 broken at random (from rng): fragments and loose
// nodes there, an intact interior in the other half.
DemSolver half_broken_block(int n, double h, double z0, const ContactConfig& contact, std::mt19937_64& rng) {
  Scene scene(h);
  scene.add_body(Box(Vec3d(0, 0, z0), Vec3d(n * h, n * h, z0 + n * h)), soft(), "block");
  SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = {0, 0, -9.81};
  cfg.contact = contact;
  DemSolver s(scene, unbreakable(1e7, h), cfg);
  std::uniform_real_distribution<double> u(0, 1);
  const Families& fam = s.families();
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    for (offset_t k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k)
      if (s.state().X.x[i] < 0.5 * n * h && u(rng) < 0.3) s.bond_history()[std::size_t(k)] = Law::broken_history();
  return s;
}

}  // namespace

TEST_CASE("a bonded pair never gets a contact force; breaking its bond makes it a Hertz contact") {
  const double h = 1e-3;
  Scene scene(h);
  scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(4 * h)), soft(), "block");
  SolverConfig cfg;
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(1e7, h), cfg);
  // Uniform 1 % compression: every face neighbour overlaps by 0.01 h.
  const Vec3d c = Vec3d::Constant(2 * h);
  s.set_displacement([&](const Vec3d& X) { return Vec3d(-0.01 * (X - c)); });
  s.compute_forces();
  CHECK(s.num_contacts() == 0);
  const auto fm = s.contact_force_magnitude();
  CHECK(*std::max_element(fm.begin(), fm.end()) == 0.0f);
  CHECK(s.num_listed_pairs() > 0);  // the face neighbours are listed, and skipped while bonded

  const index_t a = node_at(s, {1.5 * h, 1.5 * h, 1.5 * h}), b = node_at(s, {2.5 * h, 1.5 * h, 1.5 * h});
  break_pair(s, a, b);
  s.compute_forces();
  CHECK(s.num_contacts() == 1);
  // Static Hertz between two equal spheres: E* = E/(2(1-nu^2)), R* = R/2.
  const double Es = 0.5 * 1e7 / (1 - 0.0625), Rs = 0.25 * h, dn = 0.01 * h;
  const double Fn = 4.0 / 3.0 * Es * std::sqrt(Rs * dn) * dn;
  const auto& fc = s.contact_force();
  CHECK(-fc.x[std::size_t(a)] == doctest::Approx(Fn).epsilon(1e-9));
  CHECK(fc.x[std::size_t(b)] == doctest::Approx(Fn).epsilon(1e-9));
  CHECK(std::abs(fc.y[std::size_t(a)]) + std::abs(fc.z[std::size_t(a)]) < 1e-12 * Fn);
}

TEST_CASE("candidates: nodes within a horizon of the surface, plus nodes that lose a bond") {
  const double h = 1e-3;
  Scene scene(h);
  scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(10 * h)), soft(), "block");
  SolverConfig cfg;
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(1e7, h), cfg);
  // Interior nodes (all 122 bonds) are 3 layers or more from every face: 4^3.
  CHECK(s.num_contact_candidates() == 1000 - 64);
  const index_t a = node_at(s, {4.5 * h, 4.5 * h, 4.5 * h}), b = node_at(s, {5.5 * h, 4.5 * h, 4.5 * h});
  break_pair(s, a, b);
  s.step();
  CHECK(s.num_contact_candidates() == 1000 - 64 + 2);
}

TEST_CASE("momentum: node-node contact forces sum to zero to round-off; 1 and 2 threads give identical bits") {
  // 8000 free spheres, enough pairs for the contact loops to run in parallel.
  auto run = [](int threads) {
    const ThreadCount tc(threads);
    DemSolver s = packing(20, 1e-3);
    s.run(60);
    return s;
  };
  DemSolver s1 = run(1);
  DemSolver s2 = run(2);
  CHECK(s1.num_contacts() > 10000);
  CHECK(same_bits(s1.state().u, s2.state().u));
  CHECK(same_bits(s1.state().v, s2.state().v));
  CHECK(same_bits(s1.state().f, s2.state().f));
  CHECK(same_bits(s1.angular_velocity(), s2.angular_velocity()));
  CHECK(s1.wall_force(0) == s2.wall_force(0));
  // Sum of all contact forces = minus the floor's share: node-node pairs cancel.
  Vec3d sum = Vec3d::Zero();
  double largest = 0.0;
  const auto& fc = s1.contact_force();
  for (std::size_t i = 0; i < s1.num_nodes(); ++i) {
    sum += fc.get(i);
    largest = std::max(largest, fc.get(i).norm());
  }
  const Vec3d pair_sum = sum + s1.wall_force(0);
  MESSAGE("node-node contact force sum " << pair_sum.norm() << " N, largest node force " << largest << " N, "
                                         << s1.num_contacts() << " contacts");
  CHECK(pair_sum.norm() < 1e-12 * largest * std::sqrt(double(s1.num_contacts())));
}

TEST_CASE("candidate filtering changes nothing: filtered and unfiltered runs give identical bits") {
  const double h = 1e-3;
  auto run = [&](bool filter) {
    ContactConfig cc;
    cc.filter_candidates = filter;
    std::mt19937_64 rng(7);
    DemSolver s = half_broken_block(12, h, 0.0, cc, rng);
    std::uniform_real_distribution<double> u(0, 1);
    for (std::size_t i = 0; i < s.num_nodes(); ++i) s.state().v.set(i, 0.05 * Vec3d(u(rng), u(rng), u(rng)));
    s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = 0.3});
    s.set_time_step(0.5 * s.stable_dt());
    s.run(100);
    return s;
  };
  DemSolver a = run(true), b = run(false);
  CHECK(a.num_contact_candidates() < b.num_contact_candidates());
  CHECK(a.num_contacts() == b.num_contacts());
  CHECK(same_bits(a.state().u, b.state().u));
  CHECK(same_bits(a.state().v, b.state().v));
  CHECK(same_bits(a.angular_velocity(), b.angular_velocity()));
}

TEST_CASE("history survives rebuilds: forced rebuilds every step during a sliding contact see the same, continuous tangential force") {
  // A 2x2x2 PD block held in x and y rests on a frictional wall that slides
  // in x: the friction ramps up (Mindlin spring) to mu m g, then slides at
  // that limit. Same node-node: the block rests on a second block that slides.
  const double h = 1e-3, mu = 0.4, g = 9.81;
  for (bool on_plate : {false, true}) {
    CAPTURE(on_plate);
    auto run = [&](bool rebuild_every_step) {
      Scene scene(h);
      const double z0 = on_plate ? 2 * h : 0.0;  // boxes of 2 h: nodes at 0.5 h and 1.5 h above z0
      scene.add_body(Box(Vec3d(0, 0, z0), Vec3d(2 * h, 2 * h, z0 + 2 * h)), soft(0.5, mu), "top");
      if (on_plate) scene.add_body(Box(Vec3d(0, 0, 0), Vec3d(2 * h, 2 * h, 2 * h)), soft(0.5, mu), "bottom");
      SolverConfig cfg;
      cfg.quiet = true;
      cfg.gravity = {0, 0, -g};
      DemSolver s(scene, unbreakable(1e7, h), cfg);
      s.set_time_step(0.3 * s.stable_dt());
      const double v = 1e-4;  // slow: the ramp of the Mindlin spring takes ~500 steps
      s.prescribe_velocity(s.body_nodes(0), Vec3d::Zero(), dof_x | dof_y);
      if (on_plate) {
        s.prescribe_velocity(s.body_nodes(1), Vec3d(v, 0, 0));
      } else {
        s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .velocity = {v, 0, 0}, .friction = mu});
      }
      // Settle under gravity first, without sliding.
      if (on_plate) s.prescribe_velocity(s.body_nodes(1), Vec3d::Zero());
      else s.set_wall_velocity(0, Vec3d::Zero());
      s.run(3000);
      if (on_plate) s.prescribe_velocity(s.body_nodes(1), Vec3d(v, 0, 0));
      else s.set_wall_velocity(0, Vec3d(v, 0, 0));
      std::vector<double> ft;
      const NodeSet top = s.body_nodes(0);
      const long long r0 = s.contact_rebuilds();
      const long long steps = 3000;
      for (long long k = 0; k < steps; ++k) {
        if (rebuild_every_step) s.rebuild_contacts();
        s.step();
        double fx = 0.0;
        for (index_t i : top.nodes) fx += s.contact_force().x[std::size_t(i)];
        ft.push_back(fx);
      }
      return std::pair{ft, s.contact_rebuilds() - r0};
    };
    const auto [plain, r_plain] = run(false);
    const auto [forced, r_forced] = run(true);
    CHECK(r_forced >= (long long)forced.size());
    CHECK(r_plain < r_forced / 10);
    CHECK(same_bits(plain, forced));
    const double limit = mu * 8 * soft().rho * h * h * h * g;
    const double peak = *std::max_element(forced.begin(), forced.end());
    double jump = 0.0;
    for (std::size_t k = 1; k < forced.size(); ++k) jump = std::max(jump, std::abs(forced[k] - forced[k - 1]));
    MESSAGE((on_plate ? "node-node" : "node-wall") << ": friction reaches " << peak / limit
                                                    << " of mu m g; largest step-to-step change " << jump / limit
                                                    << " of it; " << r_forced << " rebuilds");
    CHECK(std::abs(forced.front()) < 0.1 * limit);        // starts near zero (only the damping of the slip rate)...
    CHECK(peak == doctest::Approx(limit).epsilon(0.02));  // ...slides at the Coulomb limit
    CHECK(jump < 0.05 * limit);                           // no reset of the history at a rebuild
  }
}

TEST_CASE("two PD cubes pressed together by walls: no interpenetration, the force through them equals the wall reactions") {
  const double h = 1e-3, L = 6 * h;
  Scene scene(h);
  const int A = scene.add_body(Box(Vec3d::Zero(), Vec3d(L, L, L)), soft(0.5, 0.5), "lower cube");
  const int B = scene.add_body(Box(Vec3d(0, 0, L), Vec3d(L, L, 2 * L)), soft(0.5, 0.5), "upper cube");
  SolverConfig cfg;
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(1e7, h), cfg);
  const int lower = s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = 0.5, .name = "lower"});
  const int upper = s.add_wall({.point = {0, 0, 2 * L}, .normal = {0, 0, -1}, .velocity = {0, 0, -0.01},
                                .friction = 0.5, .name = "upper"});
  s.set_time_step(0.5 * s.stable_dt());
  const NodeSet na = s.body_nodes(A), nb = s.body_nodes(B);
  // Press by 0.6 % of the height, then hold and average over the hold.
  const long long press = (long long)(0.006 * 2 * L / 0.01 / s.dt());
  s.run(press);
  s.set_wall_velocity(upper, Vec3d::Zero());
  Vec3d through = Vec3d::Zero(), lo = Vec3d::Zero(), up = Vec3d::Zero();
  double min_gap = 1e9;
  const int hold = 4000;
  for (int k = 0; k < hold; ++k) {
    s.step();
    // Contact force on A from B = all contact forces on A minus the floor's.
    Vec3d fa = Vec3d::Zero();
    for (index_t i : na.nodes) fa += s.contact_force().get(std::size_t(i));
    through += fa + s.wall_force(lower);
    lo += s.wall_force(lower);
    up += s.wall_force(upper);
    double zmax_a = -1e9, zmin_b = 1e9;
    for (index_t i : na.nodes) zmax_a = std::max(zmax_a, double(s.state().X.z[std::size_t(i)] + s.state().u.z[std::size_t(i)]));
    for (index_t i : nb.nodes) zmin_b = std::min(zmin_b, double(s.state().X.z[std::size_t(i)] + s.state().u.z[std::size_t(i)]));
    min_gap = std::min(min_gap, zmin_b - zmax_a);
  }
  through /= hold;
  lo /= hold;
  up /= hold;
  MESSAGE("mean force through the interface " << through.z() << " N, lower wall " << lo.z() << " N, upper wall "
                                              << up.z() << " N; smallest centre gap " << min_gap / h << " h");
  CHECK(up.z() > 0.0);
  CHECK(min_gap > 0.9 * h);  // the interface nodes stay apart (overlap < 10 % of h)
  CHECK(through.z() == doctest::Approx(lo.z()).epsilon(0.01));
  CHECK(through.z() == doctest::Approx(-up.z()).epsilon(0.02));
}

TEST_CASE("stable step: contact limits a DEM scene, the bond limit a PD block; both reported") {
  const double h = 1e-3;
  const Material m = soft(0.5);
  {
    Scene scene(h);
    add_free_node(scene, {0, 0, 0}, m);
    SolverConfig cfg;
    cfg.quiet = true;
    DemSolver s(scene, unbreakable(m.E, h), cfg);
    CHECK(s.stable_dt_limit() != DtLimit::bond);
    CHECK(s.stable_dt() == std::min(s.contact_stable_dt(), s.rayleigh_dt()));
    // The stiffest mode of a node of a simple cubic packing against a wall
    // at 5 % overlap is the uniform spin: the wall contact slips by R theta,
    // three pair contacts by 2 R theta: omega^2 = (St_w + 6 St_pair) R^2 / I,
    // St = 8 G* sqrt(R* dn), G*_wall = E / (2 (2 - nu)(1 + nu)), G*_pair = G*_wall / 2.
    const double R = 0.5 * h, dn = 0.05 * R, mass = m.rho * h * h * h;
    const double Gw = m.E / (2 * (2 - m.nu) * (1 + m.nu));
    const double Stw = 8 * Gw * std::sqrt(R * dn), Stp = 8 * 0.5 * Gw * std::sqrt(0.5 * R * dn);
    const double z = 0.5 * detail::hertz_damping_for_restitution(m.restitution);
    const double dt_spin = 2.0 / std::sqrt((Stw + 6 * Stp) * 2.5 / mass) * (std::sqrt(1 + z * z) - z);
    CHECK(s.contact_stable_dt() == doctest::Approx(dt_spin).epsilon(1e-9));
    const double G = m.E / (2 * (1 + m.nu));
    CHECK(s.rayleigh_dt() == doctest::Approx(3.141592653589793 * R * std::sqrt(m.rho / G) / (0.1631 * m.nu + 0.8766)));
  }
  {
    Scene scene(h);
    scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(6 * h)), m);
    SolverConfig cfg;
    cfg.quiet = true;
    DemSolver s(scene, unbreakable(m.E, h), cfg);
    CHECK(s.stable_dt_limit() == DtLimit::bond);
    CHECK(s.stable_dt() == s.bond_stable_dt());
    CHECK(s.contact_stable_dt() > s.bond_stable_dt());
    CHECK(std::string(to_string(s.stable_dt_limit())) == "bond");
  }
}

TEST_CASE("checkpoint restart with contact: the resumed run is bitwise the uninterrupted one") {
  // A damaged PD block (30 % of the bonds broken: free nodes, fragments,
  // sliding contacts with history) on a frictional floor under a moving wall.
  const double h = 1e-3;
  auto make = [&] {
    Scene scene(h);
    scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(6 * h)), soft(0.5, 0.4), "block");
    SolverConfig cfg;
    cfg.quiet = true;
    cfg.gravity = {0.3, 0, -9.81};
    auto s = std::make_unique<DemSolver>(scene, unbreakable(1e7, h), cfg);
    s->add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = 0.4, .name = "floor"});
    s->add_wall({.point = {0, 0, 6 * h}, .normal = {0, 0, -1}, .velocity = {0.001, 0, -0.05}, .friction = 0.4,
                 .name = "ram"});
    s->set_time_step(0.5 * s->stable_dt());
    return s;
  };
  auto a = make();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (auto& d : a->bond_history())
    if (u(rng) < 0.3) d = Law::broken_history();
  for (std::size_t i = 0; i < a->num_nodes(); ++i) a->state().v.set(i, 0.05 * Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
  a->run(300);
  const auto path = std::filesystem::temp_directory_path() / ("pdem_contact_ckpt_" + std::to_string(rng()) + ".bin");
  io::save_checkpoint(*a, path);
  a->run(400);
  auto b = make();
  io::load_checkpoint(*b, path);
  std::filesystem::remove(path);
  b->run(400);
  CHECK(a->num_contacts() > 50);
  CHECK(same_bits(a->state().u, b->state().u));
  CHECK(same_bits(a->state().v, b->state().v));
  CHECK(same_bits(a->angular_velocity(), b->angular_velocity()));
  CHECK(same_bits(a->contact_force(), b->contact_force()));
  CHECK(a->wall_force(1) == b->wall_force(1));
  CHECK(a->wall_position(1) == b->wall_position(1));
  auto c = make();
  c->add_wall({.point = {0, 0, 0}, .normal = {1, 0, 0}});
  CHECK_THROWS_WITH(io::load_checkpoint(*c, path.string() + ".missing"), doctest::Contains("cannot open"));
}

TEST_CASE("the contact step limit holds for a compressed frictional packing: 0.95 of it stays bounded over 4000 steps" *
          doctest::test_suite("long")) {
  // 216 free spheres in a simple cubic packing pressed by six walls to the
  // reference overlap (5 % of R at every contact), elastic, seeded with
  // small velocities and spins. Measured: the packing diverges from 1.7 times
  // the estimate (mu = 0 and 0.5); the pair estimate it replaced sat at
  // 1.49 times it.
  const double h = 1e-3, R = 0.5 * h;
  const int n = 6;
  for (double mu : {0.0, 0.5}) {
    CAPTURE(mu);
    Scene sc(h);
    Material m = soft(1.0, mu);
    sc.add_body(Box(Vec3d::Zero(), Vec3d::Constant(n * h)), m, "grains");
    SolverConfig cfg;
    cfg.quiet = true;
    DemSolver s(sc, unbreakable(m.E, h), cfg);
    for (auto& d : s.bond_history()) d = Law::broken_history();
    const double c = 0.025;  // face overlaps 2 c h = 0.05 R
    const Vec3d ctr = Vec3d::Constant(0.5 * n * h);
    s.set_displacement([&](const Vec3d& X) { return Vec3d(-c * (X - ctr)); });
    const double x0 = 0.5 * h + c * (ctr.x() - 0.5 * h) - 0.95 * R;  // wall overlap 0.05 R
    for (int a = 0; a < 3; ++a)
      for (int side = 0; side < 2; ++side)
        s.add_wall({.point = Vec3d::Unit(a) * (side == 0 ? x0 : n * h - x0),
                    .normal = Vec3d::Unit(a) * (side == 0 ? 1.0 : -1.0), .friction = mu});
    std::mt19937_64 rng(1);
    std::normal_distribution<double> g(0, 1);
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      s.angular_velocity().set(i, 1e-3 * Vec3d(g(rng), g(rng), g(rng)));
      s.state().v.set(i, 1e-6 * Vec3d(g(rng), g(rng), g(rng)));
    }
    s.set_time_step(0.95 * s.contact_stable_dt());
    double ke_max = 0.0;
    CHECK_NOTHROW(for (int k = 0; k < 4000; ++k) {
      s.step();
      const Diagnostics d = s.diagnostics();
      ke_max = std::max(ke_max, d.kinetic + d.rotational);
    });
    // The elastic energy stored at 5 % overlap bounds what can become kinetic.
    const double Es = 0.5 * m.E / (1 - m.nu * m.nu), dn = 0.05 * R;
    const double U0 = 3.0 * n * n * (n + 1) * 8.0 / 15.0 * Es * std::sqrt(0.5 * R) * std::pow(dn, 2.5);
    MESSAGE("mu " << mu << ": largest kinetic energy " << ke_max / U0 << " of the stored contact energy");
    CHECK(ke_max < U0);
  }
}

TEST_CASE("row updates change nothing: re-listing only the rows of fast nodes and new candidates gives the bits of full rebuilds") {
  // A block with 30 % of the bonds of one half broken, thrown against a
  // floor; a few loose nodes shot off at 3 m/s (each crosses skin h / 2 in a
  // few steps), and bonds of intact interior nodes broken during the run
  // (new candidates).
  const double h = 1e-3;
  auto run = [&](bool rows, int threads) {
    const ThreadCount tc(threads);
    ContactConfig cc;
    cc.row_updates = rows;
    std::mt19937_64 rng(11);
    DemSolver s = half_broken_block(14, h, 0.2 * h, cc, rng);
    std::uniform_real_distribution<double> u(0, 1);
    const Families& fam = s.families();
    std::vector<index_t> loose;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) s.state().v.set(i, Vec3d(0.02 * u(rng), 0.02 * u(rng), -0.1));
    // Free a few surface nodes entirely and shoot them off.
    for (std::size_t i = 0; i < s.num_nodes() && loose.size() < 6; ++i) {
      const Vec3d X = s.state().X.get(i);
      if (X.x() > 0.6 * h || std::abs(X.y() - 7 * h) > 3 * h || std::abs(X.z() - 7.2 * h) > 3 * h) continue;
      loose.push_back(index_t(i));
    }
    for (index_t i : loose) {
      for (offset_t k = fam.offsets[std::size_t(i)]; k < fam.offsets[std::size_t(i) + 1]; ++k) {
        s.bond_history()[std::size_t(k)] = Law::broken_history();
        const index_t j = fam.neighbors[std::size_t(k)];
        for (offset_t q = fam.offsets[std::size_t(j)]; q < fam.offsets[std::size_t(j) + 1]; ++q)
          if (fam.neighbors[std::size_t(q)] == i) s.bond_history()[std::size_t(q)] = Law::broken_history();
      }
      s.state().v.set(std::size_t(i), Vec3d(-3.0, 0.5 * (u(rng) - 0.5), 0.5 * (u(rng) - 0.5)));
    }
    s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = 0.3});
    s.set_time_step(0.5 * s.stable_dt());
    const index_t a = node_at(s, {10.5 * h, 7.5 * h, 7.7 * h}), b = node_at(s, {11.5 * h, 7.5 * h, 7.7 * h});
    for (int k = 0; k < 150; ++k) {
      if (k == 40) break_pair(s, a, b);  // two interior nodes become candidates
      s.step();
    }
    return s;
  };
  DemSolver full = run(false, 1), rows = run(true, 1), rows2 = run(true, 2);
  const RebuildCauses cf = full.contact_rebuild_causes(), cr = rows.contact_rebuild_causes();
  MESSAGE("full rebuilds: " << full.contact_rebuilds() << " (moved " << cf.moved << ", new candidates "
                            << cf.new_candidate << "); with row updates: " << rows.contact_rebuilds() << ", of which "
                            << cr.row_updates << " row updates");
  CHECK(cf.row_updates == 0);
  CHECK(cr.row_updates > 10);
  CHECK(cr.new_candidate >= 1);
  // (The trigger counts differ: a row update leaves the other nodes' x0 as
  // they were, a full rebuild moves them all.)
  CHECK(full.num_contacts() > 100);
  CHECK(full.num_contacts() == rows.num_contacts());
  for (const DemSolver* r : {&rows, &rows2}) {
    CHECK(same_bits(full.state().u, r->state().u));
    CHECK(same_bits(full.state().v, r->state().v));
    CHECK(same_bits(full.state().f, r->state().f));
    CHECK(same_bits(full.angular_velocity(), r->angular_velocity()));
    CHECK(full.wall_force(0) == r->wall_force(0));
  }
}
