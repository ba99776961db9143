// Velocity Verlet with Cundall's local damping (Cundall 1987) on NodeState,
// with the force supplied by the test: a mass on a spring under gravity
// relaxes to the static answer u* = m g / k (the damping force vanishes at
// equilibrium, so the answer is the undamped one), its mechanical energy
// about u* falls from one turning point to the next, alpha = 0 is plain
// Velocity Verlet bit for bit, and a bad alpha is refused by name.
#include <pdem/integrate/local_damping.hpp>
#include <pdem/integrate/velocity_verlet.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace {

// One node on springs of stiffness k [N/m] about the origin in x, y and z,
// with gravity g along -z.
template <class T>
struct Spring {
  pdem::NodeState<T> s;
  double m, k, g;
  Spring(double mass, double stiffness, double gravity) : m(mass), k(stiffness), g(gravity) {
    s.resize(1);
    s.mass[0] = T(m);
    s.inv_mass[0] = T(1 / m);
    s.gravity[2] = T(-g);
    s.u.x[0] = T(1e-3);  // released from rest, off its equilibrium in x and z
    s.u.z[0] = T(2e-3);
  }
  template <class I>
  void step(const I& integ, T dt) {
    integ.before_force(s, dt);
    for (int c = 0; c < 3; ++c) s.f[c][0] = T(-k) * s.u[c][0];
    integ.after_force(s, dt);
  }
  /// Static answer: u* = (0, 0, -m g / k) [m].
  double u_static_z() const { return -m * g / k; }
  /// Mechanical energy about the static answer [J].
  double energy() const {
    double e = 0;
    for (int c = 0; c < 3; ++c) {
      const double du = double(s.u[c][0]) - (c == 2 ? u_static_z() : 0.0);
      e += 0.5 * m * double(s.v[c][0]) * double(s.v[c][0]) + 0.5 * k * du * du;
    }
    return e;
  }
};

}  // namespace

TEST_CASE_TEMPLATE("local damping: a spring under gravity relaxes to the static answer m g / k, energy falling "
                   "at every turning point",
                   T, float, double) {
  const double m = 2.0, k = 800.0, g = 9.81;  // omega = 20 rad/s, u* = -24.5 mm
  const double period = 2 * std::numbers::pi * std::sqrt(m / k);
  const T dt = T(period / 100);
  Spring<T> o(m, k, g);
  const pdem::LocalDampingVerlet integ(0.2);
  const double e0 = o.energy();
  double last_turn = e0;
  int turns = 0;
  bool falling = true;
  for (int n = 0; n < 5000; ++n) {
    const double vz = double(o.s.v.z[0]);
    o.step(integ, dt);
    if ((vz > 0) != (double(o.s.v.z[0]) > 0)) {  // a turning point of z: the energy is potential only
      const double e = o.energy();
      if (e > 1e-8 * e0) falling = falling && e < last_turn;  // above the round-off of T
      last_turn = e;
      ++turns;
    }
  }
  CHECK(turns >= 6);
  CHECK(falling);
  const double tol = std::is_same_v<T, float> ? 1e-5 : 1e-8;
  CHECK(std::abs(double(o.s.u.z[0]) - o.u_static_z()) <= tol * std::abs(o.u_static_z()));
  CHECK(std::abs(double(o.s.u.x[0])) <= tol * 1e-3 * 1e3);
  CHECK(std::abs(double(o.s.v.z[0])) <= 1e3 * tol);
}

TEST_CASE("local damping: damps about pi zeta per cycle, so alpha = 0.1 takes several times as long as 0.4 to "
          "lose 99.99 % of the energy") {
  const double m = 1.0, k = 100.0, g = 0.0;
  const double dt = 2 * std::numbers::pi * std::sqrt(m / k) / 200;
  auto steps_to_relax = [&](double alpha) {
    Spring<double> o(m, k, g);
    const pdem::LocalDampingVerlet integ(alpha);
    const double e0 = o.energy();
    int n = 0;
    while (o.energy() > 1e-4 * e0 && n < 100000) {
      o.step(integ, dt);
      ++n;
    }
    return n;
  };
  const int slow = steps_to_relax(0.1), fast = steps_to_relax(0.4);
  CHECK(fast < 100000);
  CHECK(slow > 3 * fast);
}

TEST_CASE_TEMPLATE("local damping: alpha = 0 is Velocity Verlet bit for bit", T, float, double) {
  const double m = 2.0, k = 800.0, g = 9.81;
  const T dt = T(1e-3);
  Spring<T> a(m, k, g), b(m, k, g);
  for (int n = 0; n < 1000; ++n) {
    a.step(pdem::LocalDampingVerlet(0.0), dt);
    b.step(pdem::VelocityVerlet{}, dt);
  }
  for (int c = 0; c < 3; ++c) {
    CHECK(a.s.u[c][0] == b.s.u[c][0]);
    CHECK(a.s.v[c][0] == b.s.v[c][0]);
  }
}

TEST_CASE("local damping: prescribed dofs take their velocity, undamped") {
  Spring<double> o(1.0, 100.0, 0.0);
  o.s.fix[0] = pdem::dof_z;
  o.s.v_fix.z[0] = 0.5;
  for (int n = 0; n < 100; ++n) o.step(pdem::LocalDampingVerlet(0.5), 1e-3);
  CHECK(o.s.v.z[0] == 0.5);
  CHECK(o.s.u.z[0] == doctest::Approx(2e-3 + 100 * 1e-3 * 0.5).epsilon(1e-12));
}

TEST_CASE("local damping: alpha outside [0, 1) is refused, naming the parameter") {
  for (const double a : {-0.1, 1.0, std::nan("")}) {
    try {
      const pdem::LocalDampingVerlet bad(a);
      FAIL("accepted alpha = ", a);
    } catch (const pdem::InvalidArgument& e) {
      CHECK(e.parameter() == "LocalDampingVerlet.alpha");
      CHECK(std::string(e.what()).find("[0, 1)") != std::string::npos);
    }
  }
}
