// Energy account (issue 10, docs/model.md "Energy account"): each test
// compares a term of pdem::EnergyAccount with a closed form of mechanics
// (energy conservation, restitution, Coulomb's law, free fall, the energy a
// bond law dissipates), never with a number the account produced.
#include "../contact/contact_helpers.hpp"
#include "../thread_count.hpp"

#include <pdem/io/checkpoint.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>

using namespace pdem;
using namespace pdem::test;

namespace {

// Physics tests run on one thread (CTest runs executables side by side);
// thread-count independence is checked in its own case.

void print(const EnergyAccount& a, const char* what) {
  MESSAGE(std::string(what) << ": work in " << a.work_in() << " J (walls " << a.wall_work_total() << ", prescribed "
               << a.prescribed_work << ", gravity " << a.gravity_work << "); stored " << a.stored() << " (initial "
               << a.stored_initial << ": kinetic " << a.kinetic << ", rotational " << a.rotational << ", bond "
               << a.bond << ", contact " << a.contact_normal << " + " << a.contact_tangential
               << "); dissipated " << a.dissipated() << " (bonds " << a.bond_damage << ", normal dashpot "
               << a.contact_normal_damping << ", tangential dashpot " << a.contact_tangential_damping
               << ", friction " << a.friction << " of which unstored " << a.friction_unstored << ", local damping "
               << a.local_damping << "); residual "
               << a.residual());
}

// Two free nodes meet head-on at +-v (restitution e), no gravity.
struct PairImpact {
  double K0 = 0, Ucmax = 0, max_res = 0;
  EnergyAccount end;
};
PairImpact pair_impact(double e, double steps_per_contact) {
  const Scale& sc = clay;
  const double h = sc.h, R = 0.5 * h, v = sc.v;
  Scene scene(h);
  const Material m = material(sc, e, 0.3);
  add_free_node(scene, {-R * 1.01, 0, 0}, m);
  add_free_node(scene, {R * 1.01, 0, 0}, m);
  const double mass = m.rho * h * h * h;
  const HertzImpact th(m.E / (2 * (1 - m.nu * m.nu)), 0.5 * R, 0.5 * mass, 2 * v);
  SolverConfig cfg;
  cfg.dt = th.tc / steps_per_contact;
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(m.E, h), cfg);
  s.set_velocity([&](const Vec3d& X) { return Vec3d(X.x() < 0 ? v : -v, 0, 0); });
  PairImpact r;
  r.K0 = mass * v * v;  // 2 x 1/2 m v^2
  for (int k = 0; k < int(3 * steps_per_contact); ++k) {
    s.step();
    const auto a = s.energy_account();
    r.Ucmax = std::max(r.Ucmax, a.contact_normal);
    r.max_res = std::max(r.max_res, std::abs(a.residual()));
  }
  r.end = s.energy_account();
  return r;
}

}  // namespace

TEST_CASE("bilinear damage dissipation: the envelope's area minus the secant energy, to 1e-9 even for a barely "
          "damaged bond") {
  // Reference: the area under the bilinear envelope up to the largest
  // stretch s* minus the energy the secant line leaves at s*, in long
  // double by the areas themselves (an independent route; its own
  // cancellation costs 9 of its 19 digits at d = 1e-9).
  const BilinearSoftening<double> law(1.0e18, 0.004, 0.011, 0.003);
  const long double c = law.c, s1 = law.s1, sc = law.sc;
  for (const float d : {1e-9f, 1e-6f, 1e-3f, 0.1f, 0.5f, 0.9f, 1.0f}) {
    CAPTURE(d);
    const long double ss = s1 * sc / (sc - (long double)d * (sc - s1));
    const long double area = 0.5L * c * s1 * s1 + c * s1 * ((sc - s1) * (sc - s1) - (sc - ss) * (sc - ss)) / (2 * (sc - s1));
    const long double secant = 0.5L * ss * c * s1 * (sc - ss) / (sc - s1);
    const double ref = double(area - secant);
    CHECK(std::abs(detail::damage_dissipation(law, d) - ref) <= 1e-9 * ref);
  }
  CHECK(detail::damage_dissipation(law, 0.0f) == 0.0);
  CHECK(detail::damage_dissipation(law, 1.0f) == doctest::Approx(0.5 * law.c * law.s1 * law.sc).epsilon(1e-15));
}

TEST_CASE("elastic impact of two nodes: residual < 1e-3 K0 at every step and second order in dt, contact energy "
          "peaks at K0 (energy conservation: both at rest at maximum compression)") {
  const ThreadCount one(1);
  const auto r = pair_impact(1.0, 100);
  const auto r2 = pair_impact(1.0, 200);
  print(r.end, "elastic pair impact");
  MESSAGE("K0 = " << r.K0 << " J, peak contact energy " << r.Ucmax << " J, max |residual| " << r.max_res
                  << " J at 100 steps per contact, " << r2.max_res << " J at 200; final residual " << r.end.residual());
  CHECK(r.max_res < 1e-3 * r.K0);
  CHECK(std::log2(r.max_res / r2.max_res) > 1.7);  // Verlet's O(dt^2) energy error, not a leak
  CHECK(std::abs(r.end.residual()) < 1e-4 * r.K0);
  CHECK(r.Ucmax == doctest::Approx(r.K0).epsilon(0.01));
  CHECK(r.end.dissipated() < 1e-6 * r.K0);
  CHECK(r.end.kinetic == doctest::Approx(r.K0).epsilon(1e-4));
}

TEST_CASE("damped impact of two nodes (e = 0.5): dissipated = (1 - e^2) K0 within 1 % (restitution)") {
  const ThreadCount one(1);
  const double e = 0.5;
  const auto r = pair_impact(e, 100);
  print(r.end, "damped pair impact");
  CHECK(r.end.contact_normal_damping == doctest::Approx((1 - e * e) * r.K0).epsilon(0.01));
  CHECK(std::abs(r.end.residual()) < 1e-2 * r.K0);
}

TEST_CASE("free fall onto a wall under gravity: work of gravity = m g H at impact, back to ~0 at the rebound apex "
          "(e = 1); residual < 5e-4 m g H during the impact (Verlet's O(dt^2) error), < 1e-4 at the apex") {
  const ThreadCount one(1);
  const Scale& sc = clay;
  const double h = sc.h, R = 0.5 * h, g = 9.81, H = 10 * R;
  Scene scene(h);
  const Material m = material(sc, 1.0, 0.0);
  add_free_node(scene, {0, 0, R + H}, m);
  const double mass = m.rho * h * h * h, mgH = mass * g * H;
  const HertzImpact th(m.E / (1 - m.nu * m.nu), R, mass, std::sqrt(2 * g * H));
  SolverConfig cfg;
  cfg.dt = th.tc / 100;
  cfg.gravity = Vec3d(0, 0, -g);
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(m.E, h), cfg);
  s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .name = "floor"});
  double max_res = 0, Wg_impact = -1, Wg_apex = -1, Kmax = 0;
  bool bounced = false;
  for (long long k = 0; k < 10000000 && Wg_apex < 0; ++k) {
    s.step();
    const double z = s.state().X.z[0] + s.state().u.z[0], vz = s.state().v.z[0];
    if (Wg_impact < 0 && z < R) Wg_impact = s.energy_account().gravity_work;
    if (z < R || k % 64 == 0) {
      const auto a = s.energy_account();
      max_res = std::max(max_res, std::abs(a.residual()));
      Kmax = std::max(Kmax, a.kinetic);
    }
    if (z > R && vz > 0) bounced = true;
    if (bounced && vz <= 0) Wg_apex = s.energy_account().gravity_work;
  }
  print(s.energy_account(), "free fall, apex");
  MESSAGE("m g H = " << mgH << " J; gravity work at impact " << Wg_impact << ", at the apex " << Wg_apex
                     << "; max kinetic " << Kmax << "; max |residual| " << max_res);
  CHECK(Wg_impact == doctest::Approx(mgH).epsilon(2e-3));  // fall height H (+ one step's overlap)
  CHECK(std::abs(Wg_apex) < 2e-3 * mgH);                   // elastic: back to the release height
  CHECK(Kmax == doctest::Approx(mgH).epsilon(2e-3));
  CHECK(max_res < 5e-4 * mgH);
  CHECK(std::abs(s.energy_account().residual()) < 1e-4 * mgH);

  // The CSV form: one name per value, the wall's work under its name, and
  // the row closing by the account's identity
  // work_in = stored - stored_initial + dissipated + residual.
  const auto a = s.energy_account();
  const auto names = energy_columns(s);
  const auto v = a.values();
  REQUIRE(names.size() == v.size());
  auto col = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    REQUIRE(it != names.end());
    return v[std::size_t(it - names.begin())];
  };
  CHECK(col("work_floor_wall_J") == a.wall_work[0]);
  CHECK(col("work_gravity_J") == a.gravity_work);
  const double stored = col("kinetic_verlet_J") + col("rotational_J") + col("bond_energy_J") +
                        col("contact_normal_energy_J") + col("contact_tangential_energy_J");
  const double dissipated = col("dissipated_bonds_J") + col("dissipated_normal_damping_J") +
                            col("dissipated_tangential_damping_J") + col("dissipated_friction_J") +
                            col("dissipated_local_damping_J");
  CHECK(col("work_in_J") == doctest::Approx(col("work_floor_wall_J") + col("work_prescribed_J") + col("work_gravity_J")));
  CHECK(col("work_in_J") - (stored - a.stored_initial + dissipated) ==
        doctest::Approx(col("energy_residual_J")).scale(mgH));
}

TEST_CASE("a block sliding to rest on a frictional wall: friction work = 1/2 M v0^2 = mu M g d within 2 %, "
          "d = v0^2 / (2 mu g) within 2 % (Coulomb)") {
  const ThreadCount one(1);
  const Scale& sc = clay;
  const double h = sc.h, R = 0.5 * h, g = 9.81, mu = 0.5, v0 = 0.05;
  Scene scene(h);
  const Material m = material(sc, 0.5, 0.0);
  // 3 x 3 x 2 bonded nodes (they do not rotate), bottom layer at z = R.
  scene.add_body(Box(Vec3d(-1.5 * h, -1.5 * h, R - 0.5 * h), Vec3d(1.5 * h, 1.5 * h, R + 1.5 * h)), m, "block");
  REQUIRE(scene.num_nodes() == 18);
  const double M = 18 * m.rho * h * h * h;
  SolverConfig cfg;
  cfg.gravity = Vec3d(0, 0, -g);
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(m.E, h), cfg);
  s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = mu, .name = "floor"});
  s.run(4000);  // settle on the wall (damped contact)
  s.set_velocity([&](const Vec3d&) { return Vec3d(v0, 0, 0); });
  s.reset_energy_account();
  const double x0 = s.state().u.x[0];
  double max_res = 0;
  long long k = 0;
  for (; k < 1000000; ++k) {
    s.step();
    if (k % 50 == 0) max_res = std::max(max_res, std::abs(s.energy_account().residual()));
    if (k > 100 && std::abs(s.state().v.x[0]) < 1e-4 * v0) break;
  }
  s.run(500);  // rest
  const auto a = s.energy_account();
  print(a, "sliding block");
  const double d = s.state().u.x[0] - x0, K0 = 0.5 * M * v0 * v0;
  MESSAGE("stopped after " << k << " steps, d = " << d << " m (Coulomb " << v0 * v0 / (2 * mu * g) << "); 1/2 M v0^2 = "
                           << K0 << " J, mu M g d = " << mu * M * g * d << " J; max |residual| " << max_res);
  CHECK(a.friction == doctest::Approx(K0).epsilon(0.02));
  CHECK(a.friction == doctest::Approx(mu * M * g * d).epsilon(0.02));
  CHECK(d == doctest::Approx(v0 * v0 / (2 * mu * g)).epsilon(0.02));
  CHECK(max_res < 0.01 * K0);
}

namespace {

// A notched N x N x N block pulled apart by its two end layers at +-v
// (the set-up of fracture_energy_test), until it is in two pieces.
template <class Law>
struct Split {
  EnergyAccount a;
  double broken_energy = 0;   // sum over pairs broken by the run of the energy a broken bond dissipates [J]
  double damaged_energy = 0;  // the same for every pair the run damaged, broken or not [J]
  double GA = 0;              // fracture energy times the ligament area [J]
  double max_res_rel = 0;     // max |residual| / work in over the run
};

template <class Law, class MakeLaw, class BreakEnergy>
Split<Law> pull_apart(int N, int notch, double v, long long max_steps, double G, MakeLaw make, BreakEnergy per_pair) {
  const double h = 1e-3, L = N * h, W = N * h;
  Scene scene(h);
  scene.add_body(Box(Vec3d::Zero(), Vec3d(L, W, W)), Material{}, "block");
  scene.add_precrack(
      Polygon::rectangle(Vec3d(0.5 * L, 0.5 * W, 0.5 * W), Vec3d(0, 0.5 * W + h, 0), Vec3d(0, 0, 0.5 * notch * h)));
  const Law law = make(Horizon(h));
  SolverConfig cfg;
  cfg.quiet = true;
  Solver<Law> s(scene, law, cfg);
  const auto left = s.select([&](const Vec3d& X) { return X.x() < 2 * h; });
  const auto right = s.select([&](const Vec3d& X) { return X.x() > L - 2 * h; });
  s.set_velocity([&](const Vec3d& X) -> Vec3d {
    return Vec3d(v * std::clamp((X.x() - 0.5 * L) / (0.5 * L - 1.5 * h), -1.0, 1.0), 0, 0);
  });
  s.prescribe_velocity(left, Vec3d(-v, 0, 0), dof_x);
  s.prescribe_velocity(right, Vec3d(v, 0, 0), dof_x);
  const auto hist0 = s.bond_history();
  Split<Law> r;
  long long last = 0, calm = 0;
  for (long long k = 1; k <= max_steps; ++k) {
    s.step();
    if (k % 50) continue;
    const auto a = s.energy_account();
    if (a.work_in() > 0) r.max_res_rel = std::max(r.max_res_rel, std::abs(a.residual()) / a.work_in());
    const auto b = s.diagnostics().broken_bonds;
    calm = (b == last && b > 0) ? calm + 50 : 0;
    last = b;
    if (calm >= 1000 && b > (long long)(0.02 * double(s.num_bonds()))) break;
  }
  r.a = s.energy_account();
  const auto& f = s.families();
  const auto& hist = s.bond_history();
  for (std::size_t i = 0; i < f.num_nodes(); ++i)
    for (offset_t k = f.offsets[i]; k < f.offsets[i + 1]; ++k) {
      const auto j = std::size_t(f.neighbors[std::size_t(k)]);
      if (j < i || hist0[std::size_t(k)] != Law::intact_history()) continue;
      const double e = per_pair(law, (scene.position(j) - scene.position(i)).norm()) * h * h * h * h * h * h;
      if (Law::is_broken(hist[std::size_t(k)])) r.broken_energy += e;
      if (hist[std::size_t(k)] != Law::intact_history()) r.damaged_energy += e;
    }
  r.GA = G * W * (W - notch * h);
  return r;
}

}  // namespace

TEST_CASE("notched PMB block pulled apart: bond dissipation = energy of the broken bonds at s0 within 1 %, "
          "0.9 to 1.3 G0 A (fracture_energy_test); residual < 1 % of the work in" * doctest::test_suite("long")) {
  const ThreadCount one(1);
  const double E = 4.5e6, G0 = 1.0;
  using L = Pmb<double>;
  const auto r = pull_apart<L>(
      12, 4, 0.004, 14000, G0, [&](const Horizon& hz) { return L::from_material(E, G0, hz); },
      [](const L& l, double xi) { return 0.5 * double(l.c) * double(l.s0) * double(l.s0) * xi; });
  print(r.a, "PMB split");
  MESSAGE("bond dissipation / energy of the broken bonds at s0 = " << r.a.bond_damage / r.broken_energy
                                                                   << ", / G0 A = " << r.a.bond_damage / r.GA
                                                                   << "; max |residual| / work in " << r.max_res_rel);
  CHECK(r.a.bond_damage / r.broken_energy == doctest::Approx(1.0).epsilon(0.01));
  CHECK(r.a.bond_damage / r.GA > 0.9);
  CHECK(r.a.bond_damage / r.GA < 1.3);
  CHECK(r.max_res_rel < 0.01);
}

TEST_CASE("notched bilinear block pulled apart: bond dissipation between the work to break the broken bonds "
          "(c s1 sc |xi| V^2 / 2 each, docs/model.md 2.2) and that of every damaged bond; residual < 1 % of the work in" *
          doctest::test_suite("long")) {
  const ThreadCount one(1);
  const double E = 4.5e6, Gf = 1.0, su = 18e3;
  using L = BilinearSoftening<double>;
  const auto r = pull_apart<L>(
      12, 4, 0.004, 30000, Gf,
      [&](const Horizon& hz) { return L::from_material(E, su, Gf, hz, SofteningRule::energy_equivalent); },
      [](const L& l, double xi) { return 0.5 * double(l.c) * double(l.s1) * double(l.sc) * xi; });
  print(r.a, "bilinear split");
  MESSAGE("bond dissipation / work to break the broken bonds = " << r.a.bond_damage / r.broken_energy
                                                                 << ", / that of all damaged bonds "
                                                                 << r.a.bond_damage / r.damaged_energy << ", / Gf A "
                                                                 << r.a.bond_damage / r.GA << "; max |residual| / work in "
                                                                 << r.max_res_rel);
  CHECK(r.a.bond_damage >= r.broken_energy);
  CHECK(r.a.bond_damage <= r.damaged_energy);
  CHECK(r.max_res_rel < 0.01);
}

namespace {

// A 16 x 16 x 18-node PD block (4,608 nodes: the parallel paths) dropped on a
// rising frictional wall under gravity.
struct Drop {
  std::unique_ptr<DemSolver> s;
  explicit Drop(bool account) {
    const double h = clay.h, R = 0.5 * h;
    Scene scene(h);
    scene.add_body(Box(Vec3d(0, 0, R * 1.01 - 0.5 * h), Vec3d(16 * h, 16 * h, R * 1.01 + 17.5 * h)),
                   material(clay, 0.5, 0.3), "block");
    SolverConfig cfg;
    cfg.gravity = Vec3d(0, 0, -9.81);
    cfg.quiet = true;
    cfg.energy_account = account;
    s = std::make_unique<DemSolver>(scene, unbreakable(clay.E, h), cfg);
    s->add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .velocity = {0.01, 0, 0.02}, .friction = 0.3});
    s->set_velocity([](const Vec3d&) { return Vec3d(0, 0, -0.05); });
  }
};

bool same(const EnergyAccount& a, const EnergyAccount& b) {
  return a.wall_work == b.wall_work && a.prescribed_work == b.prescribed_work && a.gravity_work == b.gravity_work &&
         a.kinetic == b.kinetic && a.rotational == b.rotational && a.bond == b.bond &&
         a.contact_normal == b.contact_normal && a.contact_tangential == b.contact_tangential &&
         a.stored_initial == b.stored_initial && a.bond_damage == b.bond_damage &&
         a.contact_normal_damping == b.contact_normal_damping &&
         a.contact_tangential_damping == b.contact_tangential_damping && a.friction == b.friction &&
         a.steps == b.steps;
}

}  // namespace

TEST_CASE("the account observes only (trajectory bitwise the same without it), is bitwise the same on 1 and 2 "
          "threads, and a resumed run's account equals the uninterrupted one") {
  const int steps = 120;
  Drop a(true), b(false), c(true), d(true);
  {
    const ThreadCount one(1);
    a.s->run(steps);
    b.s->run(steps);
  }
  {
    const ThreadCount two(2);
    c.s->run(steps);
    d.s->run(steps / 2);
    const auto file = std::filesystem::temp_directory_path() / "pdem_energy_account_test.ckp";
    io::save_checkpoint(*d.s, file);
    Drop e(true);
    io::load_checkpoint(*e.s, file);
    std::filesystem::remove(file);
    e.s->run(steps - steps / 2);
    print(e.s->energy_account(), "resumed drop");
    CHECK(same(e.s->energy_account(), a.s->energy_account()));
  }
  const auto& sa = a.s->state();
  const auto& sb = b.s->state();
  bool traj = true;
  for (std::size_t i = 0; i < sa.size(); ++i)
    traj = traj && sa.u.get(i) == sb.u.get(i) && sa.v.get(i) == sb.v.get(i);
  CHECK(traj);
  CHECK(same(a.s->energy_account(), c.s->energy_account()));
  const auto acc = a.s->energy_account();
  print(acc, "drop on a rising wall");
  CHECK(acc.wall_work_total() != 0.0);
  CHECK(std::abs(acc.residual()) < 0.01 * (std::abs(acc.work_in()) + acc.stored_initial));
}

TEST_CASE("local damping: a block falling under gravity loses alpha M g d to the damping (a_d = (1 - alpha) g), "
          "and an oscillating block's decay is in local_damping, not in the residual") {
  const ThreadCount one(1);
  const double h = 1e-3, g = 9.81, alpha = 0.2;
  Material m;
  m.rho = 2000.0;
  const Law law = unbreakable(1e7, h);
  {
    Scene scene(h);
    scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(3 * h)), m, "block");
    SolverConfig cfg;
    cfg.quiet = true;
    cfg.gravity = {0, 0, -g};
    Solver<Law, NoContact, CellListSearch, LocalDampingVerlet> s(scene, law, cfg, {}, LocalDampingVerlet(alpha));
    s.set_time_step(0.5 * s.stable_dt());
    s.run(4000);
    const auto a = s.energy_account();
    double M = 0.0, d = 0.0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      M += double(s.state().mass[i]);
      d += -double(s.state().u.z[i]) * double(s.state().mass[i]);
    }
    d /= M;
    print(a, "damped fall");
    MESSAGE("fell " << d << " m; local damping " << a.local_damping << " J against alpha M g d = " << alpha * M * g * d);
    CHECK(a.local_damping == doctest::Approx(alpha * M * g * d).epsilon(0.01));
    CHECK(std::abs(a.residual()) < 1e-3 * a.work_in());
  }
  {
    Scene scene(h);
    scene.add_body(Box(Vec3d::Zero(), Vec3d(8 * h, 3 * h, 3 * h)), m, "bar");
    SolverConfig cfg;
    cfg.quiet = true;
    Solver<Law, NoContact, CellListSearch, LocalDampingVerlet> s(scene, law, cfg, {}, LocalDampingVerlet(alpha));
    s.set_time_step(0.5 * s.stable_dt());
    // A standing wave along the bar: a velocity field that sums to zero.
    for (std::size_t i = 0; i < s.num_nodes(); ++i)
      s.state().v.set(i, Vec3d(0.05 * std::cos(3.14159265358979 * s.state().X.x[i] / (8 * h)), 0, 0));
    s.run(3000);
    const auto a = s.energy_account();
    print(a, "damped oscillation");
    MESSAGE("local damping " << a.local_damping << " J of the initial " << a.stored_initial << " J");
    CHECK(a.local_damping > 0.5 * a.stored_initial);              // the oscillation is mostly damped out...
    CHECK(std::abs(a.residual()) < 0.01 * a.local_damping);      // ...and the account says where it went
  }
}
