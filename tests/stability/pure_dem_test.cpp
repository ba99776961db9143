// A body whose bonds are all broken is pure DEM: 216 free Hertz-Mindlin
// spheres of diameter h in a box of six rigid walls, shaken by random
// velocities. Elastic (e = 1) and frictionless, the total energy (kinetic,
// rotational and the Hertz potential 8/15 E* sqrt(R*) dn^(5/2) of every
// pair and wall contact) is conserved; with damping and friction it can
// only decrease. Nothing may leave the box or go non-finite.
//
// The contact limit is the pair estimate (one Hertz contact of the reduced
// mass at 5 % overlap). A packed node has up to six contacts: measured, at
// 0.8 of that limit the elastic packing gains energy steadily (+8 % in
// 20,000 steps, +27 % in 60,000; binary impacts at the same dt keep
// e = 1 within 0.4 %), at 0.6 +5 % in 80,000, at 0.4 and below it stays
// within 0.5 %. The conservation tests run at 0.4; the last case records
// the drift at 0.8.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3, R = 0.5 * h;
constexpr int n = 6;
using DemSolver = Solver<Pmb<double>, HertzMindlin<double>>;

struct Shaken {
  Material mat;
  DemSolver s;
  Shaken(double e, double mu, double dt_fraction)
      : mat([&] {
          Material m;
          m.restitution = e;
          m.friction = mu;
          return m;
        }()),
        s(scene(mat), Pmb<double>::from_material(mat.E, 1e9, Horizon(h)), config()) {
    for (auto& d : s.bond_history()) d = Pmb<double>::broken_history();
    for (int a = 0; a < 3; ++a)
      for (int side = 0; side < 2; ++side) {
        Wall w;
        w.normal = Vec3d::Unit(a) * (side == 0 ? 1.0 : -1.0);
        w.point = Vec3d::Unit(a) * (side == 0 ? 0.0 : n * h);
        w.friction = mu;
        s.add_wall(w);
      }
    // The bond limit was computed from the families at construction; with
    // every bond broken only the contact limits remain.
    s.set_time_step(dt_fraction * std::min(s.contact_stable_dt(), s.rayleigh_dt()));
    random_velocity(s, 0.1);
  }
  static Scene scene(const Material& m) {
    Scene sc(h);
    sc.add_body(Box(Vec3d::Zero(), Vec3d::Constant(n * h)), m, "grains");
    return sc;
  }
  static SolverConfig config() {
    SolverConfig c;
    c.quiet = true;
    return c;
  }

  // Kinetic + rotational + Hertz potential [J]; largest overlap / R.
  std::pair<double, double> energy() const {
    const auto d = s.diagnostics();
    const double Es_pair = 1.0 / (2.0 * (1 - mat.nu * mat.nu) / mat.E), Es_wall = mat.E / (1 - mat.nu * mat.nu);
    double U = 0.0, worst = 0.0;
    const std::size_t N = s.num_nodes();
    std::vector<Vec3d> x(N);
    for (std::size_t i = 0; i < N; ++i) x[i] = s.state().X.get(i) + s.state().u.get(i);
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t j = i + 1; j < N; ++j) {
        const double dn = 2 * R - (x[i] - x[j]).norm();
        if (dn > 0) {
          U += 8.0 / 15.0 * Es_pair * std::sqrt(0.5 * R) * std::pow(dn, 2.5);
          worst = std::max(worst, dn / R);
        }
      }
      for (int a = 0; a < 3; ++a)
        for (double dn : {R - x[i][a], R - (n * h - x[i][a])})
          if (dn > 0) {
            U += 8.0 / 15.0 * Es_wall * std::sqrt(R) * std::pow(dn, 2.5);
            worst = std::max(worst, dn / R);
          }
    }
    return {d.kinetic + d.rotational + U, worst};
  }
};

}  // namespace

// Every case here is long (thousands of steps of code the other tests run too):
// the sanitizer build does not build this file (tests/CMakeLists.txt).
TEST_SUITE_BEGIN("long");

TEST_CASE("pure DEM (every bond broken), elastic and frictionless, at 0.4 of the contact limit: total energy "
          "conserved within 1 % over 10,000 steps, overlaps small, nothing escapes") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  Shaken b(1.0, 0.0, 0.4);
  REQUIRE(b.s.diagnostics().broken_bonds == b.s.diagnostics().bonds);
  const double e0 = b.energy().first;
  double lo = 1e300, hi = 0.0, worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    b.s.run(20);
    const auto [e, w] = b.energy();
    lo = std::min(lo, e / e0);
    hi = std::max(hi, e / e0);
    worst = std::max(worst, w);
  }
  MESSAGE("dt = " << b.s.dt() << " s (contact limit " << b.s.contact_stable_dt() << " s, Rayleigh "
                  << b.s.rayleigh_dt() << " s): E in [" << lo << ", " << hi << "] E0, largest overlap " << worst
                  << " R");
  CHECK(all_finite(b.s));
  CHECK(hi < 1.01);
  CHECK(lo > 0.99);
  CHECK(worst < 0.2);
}

TEST_CASE("pure DEM with restitution 0.5 and friction 0.5: energy never rises above E0 (+0.1 %) and is dissipated") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  Shaken b(0.5, 0.5, 0.4);
  const double e0 = b.energy().first;
  double hi = 0.0, worst = 0.0, last = 0.0;
  for (int k = 0; k < 500; ++k) {
    b.s.run(20);
    const auto [e, w] = b.energy();
    hi = std::max(hi, e / e0);
    worst = std::max(worst, w);
    last = e / e0;
  }
  MESSAGE("E at most " << hi << " E0, finally " << last << " E0, largest overlap " << worst << " R");
  CHECK(all_finite(b.s));
  CHECK(hi < 1.001);
  CHECK(last < 0.5);
  CHECK(worst < 0.2);
}

TEST_CASE("pure DEM at 0.8 of the pair contact limit: stays finite and contained; the energy drifts up (+8 % "
          "measured in 20,000 steps, bounded here by 15 %) because the pair estimate ignores a packing's coordination") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  Shaken b(1.0, 0.0, 0.8);
  const double e0 = b.energy().first;
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    b.s.run(200);
    worst = std::max(worst, b.energy().second);
  }
  const double gain = b.energy().first / e0 - 1;
  MESSAGE("0.8 contact limit: energy gain " << gain << " after 20,000 steps, largest overlap " << worst << " R");
  CHECK(all_finite(b.s));
  CHECK(worst < 0.2);
  CHECK(gain < 0.15);
}

TEST_SUITE_END();
