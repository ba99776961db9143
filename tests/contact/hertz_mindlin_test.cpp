// The Hertz-Mindlin contact law (docs/model.md 3), pointwise and in node-node
// impacts: expectations are Hertz (1882), Mindlin (1949) and Coulomb closed
// forms, and the restitution coefficient given as input.

#include "contact_helpers.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

using namespace pdem;
using namespace pdem::test;

TEST_CASE_TEMPLATE("pair constants are the Hertz/Mindlin effective moduli; a rigid wall adds nothing", T, float, double) {
  Material a, b;
  a.E = 1e7;
  a.nu = 0.2;
  b.E = 3e7;
  b.nu = 0.35;
  a.friction = 0.4;
  b.friction = 0.7;
  a.restitution = 0.9;
  b.restitution = 0.6;
  const auto p = HertzMindlin<T>::pair(a, b);
  CHECK(double(p.Estar) == doctest::Approx(1.0 / ((1 - 0.04) / 1e7 + (1 - 0.35 * 0.35) / 3e7)).epsilon(1e-6));
  CHECK(double(p.Gstar) ==
        doctest::Approx(1.0 / (2 * (2 - 0.2) * 1.2 / 1e7 + 2 * (2 - 0.35) * 1.35 / 3e7)).epsilon(1e-6));
  CHECK(double(p.mu) == doctest::Approx(0.4));  // the smaller coefficient
  CHECK(double(p.gamma) == doctest::Approx(detail::hertz_damping_for_restitution(0.6)).epsilon(1e-6));
  const auto w = HertzMindlin<T>::wall(a, 0.25);
  CHECK(double(w.Estar) == doctest::Approx(1e7 / (1 - 0.04)).epsilon(1e-6));
  CHECK(double(w.Gstar) == doctest::Approx(1e7 / (2 * 1.8 * 1.2)).epsilon(1e-6));
  CHECK(double(w.mu) == doctest::Approx(0.25));
  a.restitution = 1.0;
  CHECK(HertzMindlin<T>::wall(a, 0.0).gamma == T(0));  // e = 1: ln e = 0, no damping
  CHECK(HertzMindlin<T>::beta(1.0) == 0.0);
}

TEST_CASE_TEMPLATE("pointwise force: Hertz at rest, Mindlin increment, Coulomb cap, rotation keeps |ft|", T, float, double) {
  using V = typename HertzMindlin<T>::vec_type;
  Material m;
  m.E = 1e7;
  m.nu = 0.25;
  m.restitution = 1.0;
  const auto p = HertzMindlin<T>::wall(m, 0.5);
  const HertzMindlin<T> law{};
  const T R = T(1e-3), ms = T(1e-6), dn = T(1e-6), dt = T(1e-7);
  const V n(0, 0, 1);
  V ft = V::Zero();
  // At rest: F = 4/3 E* sqrt(R dn) dn along n, no tangential force.
  V F = law.force(p, R, ms, dn, n, V::Zero(), dt, ft);
  const double Fn = 4.0 / 3.0 * double(p.Estar) * std::sqrt(double(R) * double(dn)) * double(dn);
  CHECK(double(F.z()) == doctest::Approx(Fn).epsilon(1e-5));
  CHECK(F.x() == T(0));
  // Sliding by v_t dt: ft = -St v_t dt (elastic, e = 1 so no damping).
  const T vt = T(1e-4);
  F = law.force(p, R, ms, dn, n, V(vt, 0, 0), dt, ft);
  const double St = 8.0 * double(p.Gstar) * std::sqrt(double(R) * double(dn));
  CHECK(double(F.x()) == doctest::Approx(-St * double(vt) * double(dt)).epsilon(1e-5));
  CHECK(double(ft.x()) == doctest::Approx(-St * double(vt) * double(dt)).epsilon(1e-5));
  // A large slip is capped at mu Fn and the spring sits at the cap.
  F = law.force(p, R, ms, dn, n, V(T(1e3), 0, 0), dt, ft);
  CHECK(double(-F.x()) == doctest::Approx(0.5 * Fn).epsilon(1e-5));
  CHECK(double(-ft.x()) == doctest::Approx(0.5 * Fn).epsilon(1e-5));
  // The normal turns by 10 degrees: the kept force is projected on the new
  // tangent plane and rescaled to its old magnitude.
  const double a = 10.0 * std::numbers::pi / 180.0;
  const V n2(T(std::sin(a)), 0, T(std::cos(a)));
  const double before = double(ft.norm());
  F = law.force(p, R, ms, dn, n2, V::Zero(), dt, ft);
  CHECK(double(ft.norm()) == doctest::Approx(before).epsilon(1e-5));
  CHECK(std::abs(double(ft.dot(n2))) < 1e-6 * before);
}

TEST_CASE("calibrated damping: the clipped damped Hertz ODE rebounds at exactly e; closed-form beta would not") {
  for (double e : {0.05, 0.2, 0.5, 0.8, 0.95}) {
    CAPTURE(e);
    const double g = detail::hertz_damping_for_restitution(e);
    CHECK(detail::hertz_restitution(g) == doctest::Approx(e).epsilon(1e-9));
    // The closed form (unclipped law) under-damps the clipped law.
    const double g0 = -2.0 * std::sqrt(5.0 / 6.0) * HertzMindlin<double>::beta(e);
    CHECK(detail::hertz_restitution(g0) > e);
  }
  CHECK(detail::hertz_restitution(0.0) == doctest::Approx(1.0).epsilon(1e-9));
}

namespace {

struct PairImpact {
  double dmax = 0.0, fmax = 0.0, tc = 0.0, e = 0.0, px = 0.0;
};

// Two free nodes on the x axis approach at relative speed v (each v/2).
PairImpact pair_impact(const Scale& sc, double e, double steps_per_contact) {
  const double h = sc.h, R = 0.5 * h, v = sc.v;
  Scene scene(h);
  const Material m = material(sc, e);
  add_free_node(scene, {0, 0, 0}, m, "left");
  add_free_node(scene, {2 * R * 1.002, 0, 0}, m, "right");
  const double mass = m.rho * h * h * h, Es = 0.5 * m.E / (1 - m.nu * m.nu);
  const HertzImpact th(Es, 0.5 * R, 0.5 * mass, v);
  SolverConfig cfg;
  cfg.dt = th.tc / steps_per_contact;
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(m.E, h), cfg);
  s.set_velocity([&](const Vec3d& X) { return Vec3d(X.x() < R ? 0.5 * v : -0.5 * v, 0, 0); });
  auto gap = [&] {
    const auto& st = s.state();
    return (st.X.x[1] + st.u.x[1]) - (st.X.x[0] + st.u.x[0]);
  };
  PairImpact out;
  double prev = 2 * R - gap(), t_on = -1;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    const double dn = 2 * R - gap();
    out.dmax = std::max(out.dmax, dn);
    out.fmax = std::max(out.fmax, double(s.contact_force_magnitude()[0]));
    if (prev <= 0 && dn > 0) t_on = s.time() - cfg.dt * dn / (dn - prev);
    if (prev > 0 && dn <= 0) {
      out.tc = s.time() - cfg.dt * dn / (dn - prev) - t_on;
      s.step();
      out.e = (s.state().v.x[1] - s.state().v.x[0]) / v;
      out.px = mass * (s.state().v.x[0] + s.state().v.x[1]);
      break;
    }
    prev = dn;
  }
  return out;
}

}  // namespace

TEST_CASE("elastic impact of two free nodes: max overlap, max force and duration within 1 % of Hertz theory, two scales") {
  for (const Scale& sc : {clay, steel}) {
    const std::string name = sc.name;
    CAPTURE(name);
    const double h = sc.h, R = 0.5 * h, mass = sc.rho * h * h * h;
    // Two equal spheres: E* = E / (2 (1 - nu^2)), R* = R/2, m* = m/2.
    const HertzImpact th(0.5 * sc.E / (1 - sc.nu * sc.nu), 0.5 * R, 0.5 * mass, sc.v);
    const PairImpact got = pair_impact(sc, 1.0, 2000.0);
    MESSAGE(name << ": dmax err " << rel_err(got.dmax, th.dmax) << ", fmax err " << rel_err(got.fmax, th.fmax)
                 << ", tc err " << rel_err(got.tc, th.tc) << ", e " << got.e);
    CHECK(rel_err(got.dmax, th.dmax) < 0.01);
    CHECK(rel_err(got.fmax, th.fmax) < 0.01);
    CHECK(rel_err(got.tc, th.tc) < 0.01);
    CHECK(rel_err(got.e, 1.0) < 0.01);
    CHECK(std::abs(got.px) < 1e-12 * mass * sc.v);  // momentum conserved
  }
}

TEST_CASE("damped impact of two free nodes: restitution from velocities equals the input e within 1 % (e = 0.2, 0.5, 0.8)") {
  for (const Scale& sc : {clay, steel})
    for (double e : {0.2, 0.5, 0.8}) {
      const std::string name = sc.name;
      CAPTURE(name);
      CAPTURE(e);
      const PairImpact got = pair_impact(sc, e, 2000.0);
      MESSAGE(name << " e = " << e << ": measured " << got.e << " (err " << rel_err(got.e, e) << ")");
      CHECK(rel_err(got.e, e) < 0.01);
    }
}

TEST_CASE("float solver: a node-wall impact in float keeps the restitution within 1 %") {
  using FSolver = Solver<Pmb<float>, HertzMindlin<float>>;
  const Scale sc = clay;
  const double h = sc.h, R = 0.5 * h;
  Scene scene(h);
  const Material m = material(sc, 0.5);
  add_free_node(scene, {0.01, 0.02, R * 1.002}, m);  // away from the origin: float positions
  const double mass = m.rho * h * h * h, Es = m.E / (1 - m.nu * m.nu);
  SolverConfig cfg;
  cfg.dt = HertzImpact(Es, R, mass, sc.v).tc / 2000;
  cfg.quiet = true;
  FSolver s(scene, Pmb<float>::from_material(m.E, 1e9, Horizon(h)), cfg);
  s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}});
  s.set_velocity([&](const Vec3d&) { return Vec3d(0, 0, -sc.v); });
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    if (s.num_contacts() > 0) touched = true;
    else if (touched) break;
  }
  const double e = s.state().v.z[0] / sc.v;
  MESSAGE("float: e = " << e);
  CHECK(rel_err(e, 0.5) < 0.01);
}
