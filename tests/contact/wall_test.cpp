// Node-wall contact (docs/model.md 3): every expectation is a closed form of
// rigid-body or Hertz contact mechanics, never a number the code produced.

#include "contact_helpers.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

using namespace pdem;
using namespace pdem::test;

namespace {

struct Impact {
  double dmax = 0.0, fmax = 0.0, tc = 0.0, v_in = 0.0, v_out = 0.0;
};

// A free node falls on a wall z = 0 (normal +z) at speed v; the overlap,
// the wall force and the contact time are sampled every step, the two ends
// of the contact interpolated linearly between steps.
Impact wall_impact(const Scale& sc, double e, double v, double steps_per_contact) {
  const double h = sc.h, R = 0.5 * h;
  Scene scene(h);
  const Material m = material(sc, e);
  add_free_node(scene, {0, 0, R * 1.002}, m);
  const double mass = m.rho * h * h * h, Es = m.E / (1 - m.nu * m.nu);
  const HertzImpact th(Es, R, mass, v);
  SolverConfig cfg;
  cfg.dt = th.tc / steps_per_contact;
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(m.E, h), cfg);
  s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .name = "floor"});
  s.set_velocity([&](const Vec3d&) { return Vec3d(0, 0, -v); });
  Impact out;
  out.v_in = v;
  double prev_dn = R - s.state().X.z[0];
  double t_on = -1.0;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    const double z = s.state().X.z[0] + s.state().u.z[0];
    const double dn = R - z;
    out.dmax = std::max(out.dmax, dn);
    out.fmax = std::max(out.fmax, -s.wall_force(0).z());
    if (prev_dn <= 0.0 && dn > 0.0) t_on = s.time() - cfg.dt * dn / (dn - prev_dn);
    if (prev_dn > 0.0 && dn <= 0.0) {
      out.tc = s.time() - cfg.dt * dn / (dn - prev_dn) - t_on;
      // Free flight after the contact: the velocity is the rebound velocity.
      s.step();
      out.v_out = s.state().v.z[0];
      break;
    }
    prev_dn = dn;
  }
  return out;
}

}  // namespace

TEST_CASE("wall API: position, displacement, velocity, names, force sign and bad input") {
  const double h = 1e-3;
  Scene scene(h);
  add_free_node(scene, {0, 0, 0.5e-3}, Material{});
  SolverConfig cfg;
  cfg.quiet = true;
  DemSolver s(scene, unbreakable(4.5e6, h), cfg);
  s.prescribe_velocity(s.body_nodes(0), Vec3d::Zero());  // held: the rising wall presses into it
  const int a = s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 2}, .velocity = {0, 0, 1e-3}, .name = "lower"});
  const int b = s.add_wall({.point = {0, 0, 0.01}, .normal = {0, 0, -1}});
  CHECK(a == 0);
  CHECK(b == 1);
  CHECK(s.num_walls() == 2);
  CHECK(s.wall(a).normal.norm() == doctest::Approx(1.0));  // normalised
  CHECK(s.wall(a).name == "lower");
  CHECK(s.wall(b).name == "wall1");
  s.run(100);
  CHECK(s.wall_displacement(a) == doctest::Approx(100 * s.dt() * 1e-3).epsilon(1e-12));
  CHECK(s.wall_position(a).z() == doctest::Approx(100 * s.dt() * 1e-3).epsilon(1e-12));
  CHECK(s.wall_displacement(b) == 0.0);
  s.set_wall_velocity(b, {0, 0, -2e-3});
  s.run(10);
  // Moving along -z is moving along the wall's normal -z: positive displacement.
  CHECK(s.wall_displacement(b) == doctest::Approx(10 * s.dt() * 2e-3).epsilon(1e-12));
  // The lower wall pushes the node up: the node pushes the wall down.
  CHECK(s.wall_force(a).z() < 0.0);
  CHECK(s.num_contacts() == 1);
  CHECK(s.contact_force_magnitude()[0] == doctest::Approx(-s.wall_force(a).z()));

  auto message = [&](const Wall& w) {
    try {
      s.add_wall(w);
    } catch (const InvalidArgument& e) {
      return e.parameter();
    }
    return std::string("no throw");
  };
  CHECK(message({.point = {0, 0, 0}, .normal = {0, 0, 0}}) == "Wall.normal");
  CHECK(message({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = -0.1}) == "Wall.friction");
  CHECK(message({.point = {0, 0, 0}, .normal = {0, 0, 1}, .velocity = {0, NAN, 0}}) == "Wall.velocity");
  CHECK_THROWS_AS(s.wall_force(7), InvalidArgument);
  CHECK_THROWS_AS(s.set_wall_velocity(0, {INFINITY, 0, 0}), InvalidArgument);
}

TEST_CASE("bad contact input throws naming it: restitution outside (0, 1], negative friction") {
  Scene scene(1e-3);
  Material m;
  m.restitution = 0.0;
  CHECK_THROWS_WITH_AS(add_free_node(scene, {0, 0, 0}, m), doctest::Contains("Material.restitution"), InvalidArgument);
  m.restitution = 1.2;
  CHECK_THROWS_WITH_AS(add_free_node(scene, {0, 0, 0}, m), doctest::Contains("Material.restitution"), InvalidArgument);
  m.restitution = 0.5;
  m.friction = -0.5;
  CHECK_THROWS_WITH_AS(add_free_node(scene, {0, 0, 0}, m), doctest::Contains("Material.friction"), InvalidArgument);
  CHECK_THROWS_WITH_AS(HertzMindlin<double>::wall(Material{}, -1.0), doctest::Contains("Wall.friction"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(HertzMindlin<double>::beta(0.0), doctest::Contains("restitution"), InvalidArgument);
  ContactConfig c;
  c.skin = 0.0;
  CHECK_THROWS_WITH_AS(c.validate(), doctest::Contains("ContactConfig.skin"), InvalidArgument);
}

TEST_CASE("elastic node-wall impact: max overlap, max force and duration within 1 % of Hertz theory, two scales") {
  for (const Scale& sc : {clay, steel}) {
    const std::string name = sc.name;
    CAPTURE(name);
    const double h = sc.h, R = 0.5 * h, mass = sc.rho * h * h * h, Es = sc.E / (1 - sc.nu * sc.nu);
    const HertzImpact th(Es, R, mass, sc.v);
    const Impact got = wall_impact(sc, 1.0, sc.v, 2000.0);
    MESSAGE(name << ": dmax err " << rel_err(got.dmax, th.dmax) << ", fmax err " << rel_err(got.fmax, th.fmax)
                    << ", tc err " << rel_err(got.tc, th.tc) << ", e " << got.v_out / got.v_in);
    CHECK(rel_err(got.dmax, th.dmax) < 0.01);
    CHECK(rel_err(got.fmax, th.fmax) < 0.01);
    CHECK(rel_err(got.tc, th.tc) < 0.01);
    CHECK(rel_err(got.v_out, got.v_in) < 0.01);  // e = 1: no energy lost
  }
}

TEST_CASE("damped node-wall impact: restitution from velocities equals the input e within 1 % (e = 0.2, 0.5, 0.8)") {
  for (const Scale& sc : {clay, steel})
    for (double e : {0.2, 0.5, 0.8}) {
      const std::string name = sc.name;
    CAPTURE(name);
      CAPTURE(e);
      const Impact got = wall_impact(sc, e, sc.v, 2000.0);
      const double e_meas = got.v_out / got.v_in;
      MESSAGE(name << " e = " << e << ": measured " << e_meas << " (err " << rel_err(e_meas, e) << ")");
      CHECK(rel_err(e_meas, e) < 0.01);
    }
}

TEST_CASE("a node resting on a wall under gravity settles to the static Hertz overlap within 1 %, two scales") {
  for (const Scale& sc : {clay, steel}) {
    const std::string name = sc.name;
    CAPTURE(name);
    const double h = sc.h, R = 0.5 * h, g = 9.81;
    Scene scene(h);
    const Material m = material(sc, 0.3);
    add_free_node(scene, {0, 0, R}, m);
    const double mass = m.rho * h * h * h, Es = m.E / (1 - m.nu * m.nu);
    // m g = 4/3 E* sqrt(R) dn^(3/2)
    const double dn_static = std::pow(3.0 * mass * g / (4.0 * Es * std::sqrt(R)), 2.0 / 3.0);
    const double period = 2 * std::numbers::pi / std::sqrt(2 * Es * std::sqrt(R * dn_static) / mass);
    SolverConfig cfg;
    cfg.gravity = {0, 0, -g};
    cfg.dt = period / 200;
    cfg.quiet = true;
    DemSolver s(scene, unbreakable(m.E, h), cfg);
    s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}});
    s.run(200 * 60);
    const double dn = R - (s.state().X.z[0] + s.state().u.z[0]);
    MESSAGE(name << ": static overlap " << dn << " m, Hertz " << dn_static << " m, err " << rel_err(dn, dn_static));
    CHECK(rel_err(dn, dn_static) < 0.01);
    CHECK(rel_err(-s.wall_force(0).z(), mass * g) < 0.01);
  }
}

TEST_CASE("oblique impact in gross sliding: rebound tangential velocity and spin within 2 % of rigid-body impulse theory") {
  // Sliding throughout (v_t > 7/2 mu (1 + e) v_n): J_n = m (1 + e) v_n,
  // J_t = mu J_n, so v_t' = v_t - mu (1 + e) v_n and
  // omega' = R J_t / I = 5 mu (1 + e) v_n / (2 R) (I = 2/5 m R^2).
  for (const Scale& sc : {clay, steel}) {
    const std::string name = sc.name;
    CAPTURE(name);
    const double h = sc.h, R = 0.5 * h, e = 0.5, mu = 0.3, vn = sc.v, vt = 3.0 * vn;
    Scene scene(h);
    const Material m = material(sc, e);
    add_free_node(scene, {0, 0, R * 1.002}, m);
    const double mass = m.rho * h * h * h, Es = m.E / (1 - m.nu * m.nu);
    SolverConfig cfg;
    cfg.dt = HertzImpact(Es, R, mass, vn).tc / 2000;
    cfg.quiet = true;
    DemSolver s(scene, unbreakable(m.E, h), cfg);
    s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = mu});
    s.set_velocity([&](const Vec3d&) { return Vec3d(vt, 0, -vn); });
    bool touched = false;
    for (int k = 0; k < 100000; ++k) {
      s.step();
      if (s.num_contacts() > 0) touched = true;
      else if (touched) break;
    }
    const double vt_th = vt - mu * (1 + e) * vn, w_th = 5.0 * mu * (1 + e) * vn / (2.0 * R);
    const double vt_got = s.state().v.x[0], w_got = s.angular_velocity().y[0];
    MESSAGE(name << ": v_t' " << vt_got << " (theory " << vt_th << ", err " << rel_err(vt_got, vt_th) << "), omega "
                    << w_got << " (theory " << w_th << ", err " << rel_err(w_got, w_th) << "), e "
                    << s.state().v.z[0] / vn);
    CHECK(rel_err(vt_got, vt_th) < 0.02);
    CHECK(rel_err(w_got, w_th) < 0.02);
    CHECK(std::abs(s.angular_velocity().x[0]) < 1e-9 * w_th);
    CHECK(std::abs(s.state().v.y[0]) < 1e-9 * vt);
  }
}

TEST_CASE("no energy gain: grazing and oblique impacts on a frictional wall never end with more kinetic energy") {
  // Translational + rotational kinetic energy after the contact <= before,
  // from gross sliding down to impacts that stick (small v_t / v_n), with an
  // elastic normal law (e = 1: friction is the only dissipation).
  const Scale sc = clay;
  const double h = sc.h, R = 0.5 * h, mu = 0.5;
  for (double e : {1.0, 0.8})
    for (double angle_deg : {1.0, 3.0, 10.0, 30.0, 45.0, 60.0, 80.0, 89.0}) {
      CAPTURE(e);
      CAPTURE(angle_deg);
      const double a = angle_deg * std::numbers::pi / 180.0, v = sc.v;
      const double vn = v * std::sin(a), vt = v * std::cos(a);  // angle measured from the wall
      Scene scene(h);
      const Material m = material(sc, e);
      add_free_node(scene, {0, 0, R * 1.0001}, m);
      const double mass = m.rho * h * h * h, Es = m.E / (1 - m.nu * m.nu);
      SolverConfig cfg;
      cfg.dt = HertzImpact(Es, R, mass, vn).tc / 1000;
      cfg.quiet = true;
      DemSolver s(scene, unbreakable(m.E, h), cfg);
      s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = mu});
      s.set_velocity([&](const Vec3d&) { return Vec3d(vt, 0, -vn); });
      const double ke0 = 0.5 * mass * v * v;
      bool touched = false;
      for (int k = 0; k < 200000; ++k) {
        s.step();
        if (s.num_contacts() > 0) touched = true;
        else if (touched) break;
      }
      REQUIRE(touched);
      const Diagnostics d = s.diagnostics();
      const double ke1 = d.kinetic + d.rotational;
      CHECK(ke1 <= ke0 * (1 + 1e-9));
      if (e == 1.0 && angle_deg == 1.0) MESSAGE("grazing 1 deg, e = 1: KE ratio " << ke1 / ke0);
    }
}

TEST_CASE("a PD block on an inclined wall stays when tan(theta) < mu and slides with g (sin theta - mu cos theta) within 2 % otherwise") {
  // The wall stays horizontal and gravity is rotated by theta about y. The
  // block (4 x 4 x 2 bonded nodes) first settles under vertical gravity.
  const double h = 1e-3, g = 9.81, mu = 0.5;
  for (double tan_theta : {0.3, 0.8}) {
    CAPTURE(tan_theta);
    Scene scene(h);
    Material m;
    m.E = 1e7;
    m.rho = 2000.0;
    m.restitution = 0.5;
    scene.add_body(Box(Vec3d::Zero(), Vec3d(4 * h, 4 * h, 2 * h)), m, "block");
    SolverConfig cfg;
    cfg.quiet = true;
    cfg.gravity = {0, 0, -g};
    DemSolver s(scene, unbreakable(m.E, h), cfg);
    s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = mu, .name = "incline"});
    s.set_time_step(0.3 * s.stable_dt());
    s.run(4000);
    const double th = std::atan(tan_theta);
    s.state().gravity[0] = g * std::sin(th);
    s.state().gravity[2] = -g * std::cos(th);
    auto mean_vx = [&] {
      double v = 0.0;
      for (std::size_t i = 0; i < s.num_nodes(); ++i) v += s.state().v.x[i];
      return v / double(s.num_nodes());
    };
    auto mean_ux = [&] {
      double u = 0.0;
      for (std::size_t i = 0; i < s.num_nodes(); ++i) u += s.state().u.x[i];
      return u / double(s.num_nodes());
    };
    const double u0 = mean_ux();
    const long long n1 = (long long)(0.005 / s.dt()), n2 = (long long)(0.015 / s.dt());
    s.run(n1);
    const double v1 = mean_vx(), t1 = s.time();
    s.run(n2);
    const double v2 = mean_vx(), t2 = s.time();
    double wmax = 0.0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) wmax = std::max(wmax, s.angular_velocity().get(i).norm());
    CHECK(wmax == 0.0);  // bonded nodes never rotate
    if (tan_theta < mu) {
      MESSAGE("tan theta = " << tan_theta << " < mu: creep " << (mean_ux() - u0) / h << " h, v " << v2 << " m/s");
      CHECK(std::abs(mean_ux() - u0) < 1e-3 * h);
      CHECK(std::abs(v2) < 1e-4 * g * std::sin(th) * (t2 - t1));
    } else {
      const double a = (v2 - v1) / (t2 - t1), a_th = g * (std::sin(th) - mu * std::cos(th));
      MESSAGE("tan theta = " << tan_theta << " > mu: a = " << a << " m/s^2, theory " << a_th << ", err "
                             << rel_err(a, a_th) << ", slid " << (mean_ux() - u0) / h << " h, "
                             << s.contact_rebuilds() << " rebuilds");
      CHECK(rel_err(a, a_th) < 0.02);
    }
  }
}

TEST_CASE("wall with a displacement history: it sits at point + u(t) and carries a resting node with it") {
  // u(t) = A (1 - cos(w t)) along z: slow (the node's contact frequency is
  // far above w) and gentle (peak acceleration A w^2 = g / 5), so the node
  // stays on the wall and follows it at the static Hertz overlap.
  const double h = 1e-3, R = 0.5 * h, g = 9.81, A = 1e-4, w = std::sqrt(0.2 * g / A);
  Scene scene(h);
  Material m;
  m.restitution = 0.3;
  add_free_node(scene, {0, 0, R}, m);
  SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = {0, 0, -g};
  DemSolver s(scene, unbreakable(m.E, h), cfg);
  const int id = s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .name = "shaker",
                             .motion = [&](double t) { return Vec3d(0, 0, A * (1 - std::cos(w * t))); }});
  s.set_time_step(0.2 * s.stable_dt());
  s.run(2000);  // settle
  double worst = 0.0, vworst = 0.0, pworst = 0.0;
  while (s.time() < 2 * 3.141592653589793 / w) {
    s.step();
    const double u = A * (1 - std::cos(w * s.time()));
    pworst = std::max({pworst, std::abs(s.wall_position(id).z() - u), std::abs(s.wall_displacement(id) - u)});
    vworst = std::max(vworst, std::abs(s.wall(id).velocity.z() - A * w * std::sin(w * (s.time() - 0.5 * s.dt()))));
    const double gap = s.state().X.z[0] + s.state().u.z[0] - u - R;  // minus the overlap
    worst = std::max(worst, std::abs(gap));
  }
  const double mass = m.rho * h * h * h, Es = m.E / (1 - m.nu * m.nu);
  const double dn_static = std::pow(3.0 * mass * 1.2 * g / (4.0 * Es * std::sqrt(R)), 2.0 / 3.0);
  MESSAGE("largest overlap " << worst << " m (static overlap at 1.2 g " << dn_static << " m); wall velocity error "
                             << vworst << " m/s of A w = " << A * w);
  CHECK(pworst < 1e-15);
  CHECK(s.num_contacts() == 1);
  CHECK(worst < 1.5 * dn_static);
  CHECK(vworst < 1e-6 * A * w);
}
