// DEM spheres of their own size (Scene::add_sphere): radius, mass and
// moment of inertia of a solid sphere, in contact through the same law as
// the lattice nodes. Expectations: Hertz's impact of two unequal spheres
// (effective radius and mass), momentum and angular momentum, the energy
// balance of a polydisperse packing settling under gravity, and Scene's
// refusals.
#include "contact_helpers.hpp"
#include "../thread_count.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

using namespace pdem;
using namespace pdem::test;

namespace {

double sphere_mass(const Material& m, double r) { return m.rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

}  // namespace

TEST_CASE("add_sphere: one node of its own radius, volume 4/3 pi r^3, mass rho V, no bonds; bad radius and overlaps "
          "are refused by name") {
  const double h = 1e-3;
  Scene scene(h);
  const Material m;
  scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(4 * h)), m, "block");
  const int b = scene.add_sphere(Vec3d(2 * h, 2 * h, 4 * h + 2.5e-3 + 1e-6), 2.5e-3, m, "ball");
  CHECK(scene.bodies()[std::size_t(b)].sphere);
  CHECK(scene.bodies()[std::size_t(b)].count == 1);
  CHECK(scene.radius().back() == 2.5e-3);
  CHECK(scene.volume().back() == doctest::Approx(4.0 / 3.0 * std::numbers::pi * std::pow(2.5e-3, 3)));
  CHECK(scene.max_radius() == 2.5e-3);
  CHECK_THROWS_WITH_AS(scene.add_sphere(Vec3d(20 * h, 0, 0), 0.0, m), doctest::Contains("Scene.add_sphere.radius"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(scene.add_sphere(Vec3d(20 * h, 0, 0), std::nan(""), m),
                       doctest::Contains("Scene.add_sphere.radius"), InvalidArgument);
  // Touching the block's top layer (centres at z = 3.5 h, radius h/2).
  const std::size_t n0 = scene.num_nodes();
  CHECK_THROWS_WITH_AS(scene.add_sphere(Vec3d(2.5 * h, 2.5 * h, 4 * h + 0.4 * h), 0.5 * h, m),
                       doctest::Contains("overlaps body 'block'"), InvalidArgument);
  CHECK_THROWS_WITH_AS(scene.add_sphere(Vec3d(2 * h, 2 * h, 4 * h + 6e-3), 1e-3, m),
                       doctest::Contains("overlaps body 'ball'"), InvalidArgument);
  CHECK(scene.num_nodes() == n0);  // a refused sphere leaves nothing behind
  CHECK(scene.max_radius() == 2.5e-3);
  // A lattice body added over a large sphere is refused too.
  CHECK_THROWS_WITH_AS(scene.add_body(Box(Vec3d(0, 0, 6 * h), Vec3d(4 * h, 4 * h, 8 * h)), m, "lid"),
                       doctest::Contains("overlaps body 'ball'"), InvalidArgument);

  SolverConfig cfg;
  cfg.quiet = true;
  const Solver<Pmb<double>, HertzMindlin<double>> s(scene, unbreakable(m.E, h), cfg);
  const std::size_t k = s.num_nodes() - 1;
  CHECK(s.state().mass[k] == doctest::Approx(sphere_mass(m, 2.5e-3)));
  CHECK(s.state().mass[0] == doctest::Approx(m.rho * h * h * h));
  CHECK(s.radius()[k] == 2.5e-3);
  CHECK(s.families().row(k).size() == 0);
}

TEST_CASE("add_sphere's overlap check (hashed) refuses exactly the spheres that overlap a node, as a check "
          "against every node does, through growing radii and a lattice body added after the spheres") {
  const double h = 1e-3;
  Scene scene(h);
  const Material m;
  scene.add_body(Box(Vec3d(0, 0, 0), Vec3d(6 * h, 6 * h, 3 * h)), m, "slab");
  // The oracle: the new sphere against every node of the scene.
  auto overlaps = [&](const Vec3d& c, double r) {
    for (std::size_t j = 0; j < scene.num_nodes(); ++j)
      if ((scene.position(j) - c).norm() < (r + scene.radius()[j]) * (1.0 - 1e-9)) return true;
    return false;
  };
  std::uint64_t state = 12345;
  auto uniform = [&] {  // a small LCG: the test needs no distribution quality
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  };
  int accepted = 0, refused = 0;
  const int n = 1500;
  for (int k = 0; k < n; ++k) {
    // Radii from 0.2 h to 2.2 h, growing with k: the sphere hash is
    // rebuilt with a larger edge several times on the way.
    const double r = h * (0.2 + 2.0 * k / n);
    const Vec3d c(h * (-4 + 14 * uniform()), h * (-4 + 14 * uniform()), h * (-4 + 12 * uniform()));
    const bool expect = overlaps(c, r);
    bool threw = false;
    try {
      scene.add_sphere(c, r, m);
    } catch (const InvalidArgument&) {
      threw = true;
    }
    CHECK(threw == expect);
    (threw ? refused : accepted) += 1;
  }
  MESSAGE(accepted << " spheres accepted, " << refused << " refused");
  CHECK(accepted > 50);
  CHECK(refused > 50);
  // A lattice body added after the spheres: refused iff one of its nodes
  // overlaps a sphere (or the slab).
  for (int k = 0; k < 40; ++k) {
    const Vec3d lo(h * (-6 + 14 * uniform()), h * (-6 + 14 * uniform()), h * (-6 + 12 * uniform()));
    const Box box(lo, lo + Vec3d(2 * h, 2 * h, 2 * h));
    Scene probe(h);
    probe.add_body(box, m, "probe");
    bool expect = false;
    for (std::size_t i = 0; i < probe.num_nodes() && !expect; ++i) expect = overlaps(probe.position(i), 0.5 * h);
    bool threw = false;
    try {
      scene.add_body(box, m);
    } catch (const InvalidArgument&) {
      threw = true;
    }
    CHECK(threw == expect);
  }
}

TEST_CASE("two spheres of different radii: max overlap, max force and duration within 1 % of Hertz theory with "
          "R* = r1 r2 / (r1 + r2) and m* = m1 m2 / (m1 + m2); elastic rebound; momentum conserved") {
  const pdem::test::ThreadCount one(1);
  for (const Scale& sc : {clay, steel}) {
    const std::string name = sc.name;
    CAPTURE(name);
    const double h = sc.h, r1 = 1.5 * h, r2 = 0.4 * h, v = sc.v;
    const Material m = material(sc, 1.0);
    Scene scene(h);
    scene.add_sphere(Vec3d::Zero(), r1, m, "big");
    scene.add_sphere(Vec3d((r1 + r2) * 1.002, 0, 0), r2, m, "small");
    const double m1 = sphere_mass(m, r1), m2 = sphere_mass(m, r2);
    const double Es = 0.5 * m.E / (1 - m.nu * m.nu), Rs = r1 * r2 / (r1 + r2), ms = m1 * m2 / (m1 + m2);
    const HertzImpact th(Es, Rs, ms, v);
    SolverConfig cfg;
    cfg.dt = th.tc / 2000;
    cfg.quiet = true;
    Solver<Pmb<double>, HertzMindlin<double>> s(scene, unbreakable(m.E, h), cfg);
    // Closing at v, the centre of mass at rest.
    s.state().v.set(0, Vec3d(v * m2 / (m1 + m2), 0, 0));
    s.state().v.set(1, Vec3d(-v * m1 / (m1 + m2), 0, 0));
    auto overlap = [&] { return (r1 + r2) - ((s.state().X.x[1] + s.state().u.x[1]) - (s.state().X.x[0] + s.state().u.x[0])); };
    double dmax = 0.0, fmax = 0.0, t_on = -1.0, tc = -1.0, prev = overlap();
    for (int k = 0; k < 100000 && tc < 0.0; ++k) {
      s.step();
      const double dn = overlap();
      dmax = std::max(dmax, dn);
      fmax = std::max(fmax, double(s.contact_force_magnitude()[0]));
      if (prev <= 0 && dn > 0) t_on = s.time() - cfg.dt * dn / (dn - prev);
      if (prev > 0 && dn <= 0) tc = s.time() - cfg.dt * dn / (dn - prev) - t_on;
      prev = dn;
    }
    s.step();
    const double e = (s.state().v.x[1] - s.state().v.x[0]) / v;
    const double p = m1 * s.state().v.x[0] + m2 * s.state().v.x[1];
    MESSAGE(name << ": dmax err " << rel_err(dmax, th.dmax) << ", fmax err " << rel_err(fmax, th.fmax) << ", tc err "
                 << rel_err(tc, th.tc) << ", e " << e);
    CHECK(rel_err(dmax, th.dmax) < 0.01);
    CHECK(rel_err(fmax, th.fmax) < 0.01);
    CHECK(rel_err(tc, th.tc) < 0.01);
    CHECK(rel_err(e, 1.0) < 0.01);
    CHECK(std::abs(p) < 1e-12 * ms * v);
  }
}

TEST_CASE("a sphere of radius 2 h resting on a wall under gravity: the Hertz overlap of its weight, and its weight on the wall") {
  // Hertz: m g = 4/3 E* sqrt(R*) dn^(3/2) at rest on a rigid wall (R* = r,
  // E* = E / (1 - nu^2)).
  const pdem::test::ThreadCount one(1);
  const double h = 1e-3, r = 2 * h, g = 9.81;
  Material m;
  m.restitution = 0.2;
  Scene scene(h);
  scene.add_sphere(Vec3d(0, 0, r), r, m, "ball");
  SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = Vec3d(0, 0, -g);
  Solver<Pmb<double>, HertzMindlin<double>> s(scene, unbreakable(m.E, h), cfg);
  s.add_wall({.point = Vec3d::Zero(), .normal = Vec3d::UnitZ()});
  const double mass = sphere_mass(m, r), Es = m.E / (1 - m.nu * m.nu);
  const double dn = std::pow(mass * g / (4.0 / 3.0 * Es * std::sqrt(r)), 2.0 / 3.0);
  // About 60 periods of the contact oscillator: damped to rest.
  const double w = std::sqrt(2.0 * Es * std::sqrt(r * dn) / mass);
  s.run(std::llround(60 * 2 * std::numbers::pi / w / s.dt()));
  const double got = r - (s.state().X.z[0] + s.state().u.z[0]);
  MESSAGE("overlap " << got << " m, Hertz " << dn << " m");
  CHECK(rel_err(got, dn) < 0.01);
  CHECK(s.wall_force(0).z() == doctest::Approx(-mass * g).epsilon(0.01));
}

TEST_CASE("a polydisperse packing poured into a box settles under gravity: the energy account closes, no energy is "
          "created, nothing leaves the box, and the spheres come to rest") {
  const pdem::test::ThreadCount one(1);
  const double h = 1e-3, L = 8e-3;  // box 8 x 8 mm, open at the top
  Material m;
  m.restitution = 0.5;
  m.friction = 0.5;
  Scene scene(h);
  // Radii between 0.3 and 0.7 mm on a loose grid of 1.6 mm (no overlap),
  // from a fixed linear congruential sequence.
  std::uint32_t q = 12345;
  auto uniform = [&q] {
    q = 1664525u * q + 1013904223u;
    return double(q >> 8) / double(1u << 24);
  };
  double rmin = 1e9, rmax = 0.0;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const double r = 0.3e-3 + 0.4e-3 * uniform();
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
        scene.add_sphere(Vec3d(1.2e-3 + 1.8e-3 * i, 1.2e-3 + 1.8e-3 * j, 1.0e-3 + 1.8e-3 * k), r, m);
      }
  SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = Vec3d(0, 0, -9.81);
  Solver<Pmb<double>, HertzMindlin<double>> s(scene, unbreakable(m.E, h), cfg);
  for (int a = 0; a < 2; ++a)
    for (int side = 0; side < 2; ++side)
      s.add_wall({.point = Vec3d::Unit(a) * (side == 0 ? 0.0 : L), .normal = Vec3d::Unit(a) * (side == 0 ? 1.0 : -1.0),
                  .friction = 0.5});
  s.add_wall({.point = Vec3d::Zero(), .normal = Vec3d::UnitZ(), .friction = 0.5});
  // Some sideways motion so that they do not stack in columns.
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    s.state().v.set(i, Vec3d(0.05 * (uniform() - 0.5), 0.05 * (uniform() - 0.5), 0));
  const long long steps = std::llround(0.3 / s.dt());  // 0.3 s: a drop of 7 mm takes 0.04 s
  double worst_gain = 0.0;
  bool inside = true;
  for (long long k = 0; k < steps; ++k) {
    s.step();
    if (k % 200 == 0) {
      const EnergyAccount a = s.energy_account();
      // Mechanical energy never above what gravity has put in.
      worst_gain = std::max(worst_gain, (a.stored() - a.stored_initial) - a.work_in());
      for (std::size_t i = 0; i < s.num_nodes(); ++i) {
        const Vec3d x = s.state().X.get(i) + s.state().u.get(i);
        inside = inside && x.x() > 0 && x.x() < L && x.y() > 0 && x.y() < L && x.z() > 0 && x.z() < 0.02;
      }
    }
  }
  const EnergyAccount a = s.energy_account();
  const auto d = s.diagnostics();
  MESSAGE("dt " << s.dt() << " s (radii " << rmin << "-" << rmax << " m), gravity work " << a.work_in()
                << " J, residual " << a.residual() / a.work_in() << " of it; kinetic + rotational at the end "
                << (d.kinetic + d.rotational) / a.work_in() << " of it; largest gain " << worst_gain / a.work_in());
  CHECK(a.work_in() > 0.0);
  CHECK(std::abs(a.residual()) < 0.01 * a.work_in());
  CHECK(worst_gain < 0.01 * a.work_in());
  CHECK(d.kinetic + d.rotational < 1e-3 * a.work_in());
  CHECK(inside);
}
