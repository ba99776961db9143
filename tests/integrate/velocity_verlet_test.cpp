// Velocity Verlet (Swope et al. 1982) on NodeState, with the force supplied
// by the test: exact for constant acceleration, second order, time
// reversible, symplectic (bounded energy error), and prescribed dofs follow
// their velocity exactly.
#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace {

// A handful of nodes stepped 10^5 times: OpenMP fork-join would dominate,
// so these run on one thread (the integrator's loops are element-wise).

// n independent 3-D harmonic oscillators of stiffness k [N/m] about the origin.
template <class T>
struct Oscillators {
  pdem::NodeState<T> s;
  double k = 0;
  Oscillators(std::size_t n, double mass, double stiffness) : k(stiffness) {
    s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      s.mass[i] = T(mass);
      s.inv_mass[i] = T(1 / mass);
    }
  }
  void forces() {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < s.size(); ++i) s.f[c][i] = T(-k) * s.u[c][i];
  }
  void step(const pdem::VelocityVerlet& vv, T dt) {
    vv.before_force(s, dt);
    forces();
    vv.after_force(s, dt);
  }
  double energy() const {
    double e = 0;
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < s.size(); ++i)
        e += 0.5 * double(s.mass[i]) * double(s.v[c][i]) * double(s.v[c][i]) +
             0.5 * k * double(s.u[c][i]) * double(s.u[c][i]);
    return e;
  }
};

}  // namespace

TEST_CASE_TEMPLATE("Verlet: free fall under gravity is exact (u = v0 t + g t^2 / 2 to round-off)", T, float, double) {
  const pdem::test::ThreadCount one(1);
  Oscillators<T> o(3, 2.0, 0.0);
  const double g[3] = {0.5, -1.0, -9.81};
  for (int c = 0; c < 3; ++c) o.s.gravity[c] = T(g[c]);
  o.s.v.set(1, pdem::Vec3d(1, 2, 3));
  const pdem::VelocityVerlet vv;
  const double dt = 1e-3;
  o.forces();
  const int n = 1000;
  for (int k = 0; k < n; ++k) o.step(vv, T(dt));
  const double t = n * dt;
  for (int c = 0; c < 3; ++c) {
    const double v0 = c + 1.0;
    CHECK(double(o.s.u[c][0]) == doctest::Approx(0.5 * g[c] * t * t).epsilon(std::is_same_v<T, float> ? 1e-4 : 1e-11));
    CHECK(double(o.s.u[c][1]) ==
          doctest::Approx(v0 * t + 0.5 * g[c] * t * t).epsilon(std::is_same_v<T, float> ? 1e-4 : 1e-11));
    CHECK(double(o.s.v[c][1]) == doctest::Approx(v0 + g[c] * t).epsilon(std::is_same_v<T, float> ? 1e-4 : 1e-11));
  }
}

TEST_CASE("Verlet: harmonic oscillator converges at second order, with the exact discrete frequency") {
  const pdem::test::ThreadCount one(1);
  // x(t) = cos(omega t); Verlet's discrete solution is cos(Omega n dt) with
  // sin(Omega dt / 2) = omega dt / 2 (closed form), and its error against the
  // exact solution at fixed T falls as dt^2.
  const double m = 1.5, k = 6.0, w = std::sqrt(k / m), T = 10.0;
  double prev = 0;
  for (int n : {200, 400, 800, 1600}) {
    Oscillators<double> o(1, m, k);
    o.s.u.x[0] = 1.0;
    o.forces();
    const double dt = T / n;
    const pdem::VelocityVerlet vv;
    for (int s = 0; s < n; ++s) o.step(vv, dt);
    const double W = 2 / dt * std::asin(0.5 * w * dt);
    CHECK(o.s.u.x[0] == doctest::Approx(std::cos(W * T)).epsilon(1e-9));
    const double err = std::abs(o.s.u.x[0] - std::cos(w * T));
    if (prev > 0) {
      MESSAGE("dt = " << dt << ": error " << err << ", ratio " << prev / err);
      CHECK(prev / err == doctest::Approx(4.0).epsilon(0.05));
    }
    prev = err;
  }
}

TEST_CASE_TEMPLATE("Verlet: time reversible (negate v, step back to the initial state) and symplectic (bounded "
                   "energy error over 100,000 steps)",
                   T, float, double) {
  const pdem::test::ThreadCount one(1);
  Oscillators<T> o(4, 1.0, 4.0);  // omega = 2
  for (std::size_t i = 0; i < 4; ++i) {
    o.s.u.set(i, pdem::Vec3d(0.1 * double(i) + 0.1, -0.2, 0.05 * double(i)));
    o.s.v.set(i, pdem::Vec3d(0.0, 0.3 * double(i), -0.1));
  }
  const auto u0 = o.s.u;
  const auto v0 = o.s.v;
  o.forces();
  const pdem::VelocityVerlet vv;
  const T dt = T(0.05);  // omega dt = 0.1
  const double e0 = o.energy();
  double emax = 0;
  for (int s = 0; s < 100000; ++s) {
    o.step(vv, dt);
    emax = std::max(emax, std::abs(o.energy() - e0) / e0);
  }
  MESSAGE("max relative energy error over 100,000 steps at omega dt = 0.1: " << emax);
  CHECK(emax < 2e-3);  // (omega dt)^2 / 4 bound of the shadow energy, no drift
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < 4; ++i) o.s.v[c][i] = -o.s.v[c][i];
  for (int s = 0; s < 100000; ++s) o.step(vv, dt);
  const double tol = std::is_same_v<T, float> ? 2e-3 : 1e-9;
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < 4; ++i) {
      CHECK(double(o.s.u[c][i]) == doctest::Approx(double(u0[c][i])).epsilon(tol).scale(0.1));
      CHECK(double(-o.s.v[c][i]) == doctest::Approx(double(v0[c][i])).epsilon(tol).scale(0.1));
    }
}

TEST_CASE("Verlet: prescribed dofs move at their velocity regardless of force and gravity; free dofs are unaffected") {
  const pdem::test::ThreadCount one(1);
  Oscillators<double> o(2, 1.0, 100.0);
  o.s.gravity[2] = -9.81;
  o.s.fix[0] = pdem::dof_x | pdem::dof_z;
  o.s.v_fix.set(0, pdem::Vec3d(0.2, 99.0, -0.1));  // y is free: its v_fix is ignored
  o.s.u.set(0, pdem::Vec3d(0.01, 0.01, 0.01));
  o.s.u.set(1, pdem::Vec3d(0.01, 0.01, 0.01));
  o.forces();
  const pdem::VelocityVerlet vv;
  const double dt = 1e-3;
  o.s.v.set(0, pdem::Vec3d(0.2, 0.0, -0.1));
  for (int s = 0; s < 500; ++s) o.step(vv, dt);
  CHECK(o.s.u.x[0] == doctest::Approx(0.01 + 0.2 * 0.5).epsilon(1e-12));
  CHECK(o.s.u.z[0] == doctest::Approx(0.01 - 0.1 * 0.5).epsilon(1e-12));
  CHECK(o.s.v.x[0] == 0.2);
  CHECK(o.s.v.z[0] == -0.1);
  // The free y dof of node 0 oscillates like node 1's y.
  CHECK(o.s.u.y[0] == doctest::Approx(o.s.u.y[1]).epsilon(1e-12));
  CHECK(std::abs(o.s.u.y[0]) <= 0.0101);
}

TEST_CASE_TEMPLATE("Verlet: one kick and drift of many nodes follow the definition dof by dof, prescribed ones "
                   "wherever they lie (blocks of 8 flags and the tail)",
                   T, float, double) {
  const std::size_t n = 37;  // four blocks of 8 flags and a tail of 5
  pdem::NodeState<T> s;
  s.resize(n);
  s.gravity[1] = T(-9.81);
  for (std::size_t i = 0; i < n; ++i) {
    s.mass[i] = T(1.0 + 0.1 * double(i));
    s.inv_mass[i] = T(1) / s.mass[i];
    for (int c = 0; c < 3; ++c) {
      s.v[c][i] = T(0.01 * double(i) - 0.2 * c);
      s.f[c][i] = T(std::sin(double(3 * i + c)));
      s.u[c][i] = T(1e-3 * double(c + 1));
      s.v_fix[c][i] = T(100.0 + double(i) + 0.5 * c);
    }
  }
  for (std::size_t i : {3u, 8u, 9u, 23u, 33u, 36u}) s.fix[i] = std::uint8_t(i % 7 + 1);  // every bit pattern
  pdem::NodeState<T> want = s;
  const T h = T(2.5e-4), dt = T(5e-4);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      const bool fixed = (want.fix[i] >> c) & 1u;
      want.v[c][i] = fixed ? want.v_fix[c][i] : want.v[c][i] + h * (want.f[c][i] * want.inv_mass[i] + want.gravity[c]);
      want.u[c][i] = want.u[c][i] + dt * want.v[c][i];
    }
  pdem::VelocityVerlet::kick(s, h);
  pdem::VelocityVerlet::drift(s, dt);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      CAPTURE(i);
      CAPTURE(c);
      CHECK(s.v[c][i] == doctest::Approx(double(want.v[c][i])).epsilon(1e-6));
      CHECK(s.u[c][i] == doctest::Approx(double(want.u[c][i])).epsilon(1e-6));
      if ((s.fix[i] >> c) & 1u) CHECK(s.v[c][i] == s.v_fix[c][i]);  // exactly
    }
}

TEST_CASE("Verlet: NodeState::spans advance their nodes exactly as a whole-state step does, and no other") {
  const std::size_t n = 9000;  // above the threads' threshold: the spans run in parallel
  pdem::NodeState<double> all;
  all.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    all.mass[i] = 2.0;
    all.inv_mass[i] = 0.5;
    for (int c = 0; c < 3; ++c) {
      all.v[c][i] = std::cos(double(i + c));
      all.f[c][i] = std::sin(double(7 * i + c));
    }
  }
  all.fix[100] = pdem::dof_all;
  all.fix[5000] = pdem::dof_y;
  const pdem::NodeState<double> start = all;
  pdem::NodeState<double> part = all;
  part.spans = {0, 1000, 4990, 5011, 8999, 9000};
  CHECK(part.integrated() == 1000 + 21 + 1);
  const pdem::VelocityVerlet vv;
  for (int k = 0; k < 3; ++k) {
    vv.before_force(all, 1e-3);
    vv.after_force(all, 1e-3);
    vv.before_force(part, 1e-3);
    vv.after_force(part, 1e-3);
  }
  auto in_spans = [&](std::size_t i) { return i < 1000 || (i >= 4990 && i < 5011) || i == 8999; };
  std::size_t same = 0, untouched = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bool eq = true, old = true;
    for (int c = 0; c < 3; ++c) {
      eq = eq && part.v[c][i] == all.v[c][i] && part.u[c][i] == all.u[c][i];
      old = old && part.v[c][i] == start.v[c][i] && part.u[c][i] == start.u[c][i];
    }
    if (in_spans(i)) same += eq ? 1 : 0;
    else untouched += old ? 1 : 0;
  }
  CHECK(same == 1022);
  CHECK(untouched == n - 1022);
}

// The rotation half kick (docs/model.md 3): every free candidate (no intact
// bond) gets omega += h tau / I with I = 2/5 m r^2, every bonded candidate
// rests, every other node is left alone; f is called once per free node.
// Candidates that are consecutive nodes take a vectorised loop by node
// number (FreeRotations::free_run), others the loop over the list: both
// against the definition, on 1 and 2 threads (bitwise equal to each other).
TEST_CASE_TEMPLATE("Verlet: the rotation half kick turns each free candidate by h tau / (2/5 m r^2), once, and "
                   "stops the bonded ones, for consecutive and scattered candidates",
                   T, float, double) {
  const std::size_t n = 9000;  // above the threads' threshold
  std::vector<T> mass(n), r2(n);
  std::vector<pdem::index_t> intact(n);
  pdem::Field3<T> tq, omega0;
  tq.resize(n);
  omega0.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    mass[i] = T(1e-3 * (1.0 + 0.01 * double(i % 17)));
    r2[i] = T(1e-6 * (1.0 + 0.02 * double(i % 5)));
    intact[i] = i % 7 == 0 ? pdem::index_t(1 + i % 3) : 0;
    for (int c = 0; c < 3; ++c) {
      tq[c][i] = T(1e-6 * std::sin(double(3 * i + c)));
      omega0[c][i] = T(std::cos(double(5 * i + c)));
    }
  }
  std::vector<pdem::index_t> run, scattered;
  for (std::size_t i = 500; i < 8700; ++i) run.push_back(pdem::index_t(i));
  for (std::size_t i = 1; i < n; i += 3) scattered.push_back(pdem::index_t(i));
  const T h = T(2.5e-7);
  for (const auto* nodes : {&run, &scattered}) {
    pdem::Field3<T> got[2];
    for (int threads : {1, 2}) {
      pdem::test::ThreadCount tc(threads);
      pdem::Field3<T>& omega = got[threads - 1];
      omega = omega0;
      pdem::FreeRotations<T> r{omega, tq, mass, *nodes, intact, r2};
      pdem::VelocityVerlet::kick_rotation(r, h);
      // The calls: a counter per node through the generic loop's callable
      // (a lambda holding a move-only object is not copyable).
      std::vector<int> calls(n, 0);
      auto counter = [&calls, own = std::make_unique<int>(0)](std::size_t i) { ++calls[i]; };
      pdem::Field3<T> scratch = omega0;
      pdem::FreeRotations<T> rc{scratch, tq, mass, *nodes, intact, r2};
      rc.for_each_free(counter);
      std::vector<std::uint8_t> listed(n, 0);
      for (pdem::index_t i : *nodes) listed[std::size_t(i)] = 1;
      std::size_t wrong = 0, wrong_calls = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const bool free = listed[i] && intact[i] == 0;
        wrong_calls += calls[i] != (free ? 1 : 0) ? 1 : 0;
        const double c = double(h) / (0.4 * double(mass[i]) * double(r2[i]));
        for (int k = 0; k < 3; ++k) {
          const double want = !listed[i]  ? double(omega0[k][i])
                              : !free     ? 0.0
                                          : double(omega0[k][i]) + c * double(tq[k][i]);
          const double tol = (sizeof(T) == 4 ? 1e-6 : 1e-14) * std::max(1.0, std::abs(want));
          wrong += std::abs(double(omega[k][i]) - want) <= tol ? 0 : 1;
        }
      }
      CAPTURE(nodes->size());
      CAPTURE(threads);
      CHECK(wrong == 0);
      CHECK(wrong_calls == 0);
    }
    for (int k = 0; k < 3; ++k) CHECK(got[0][k] == got[1][k]);
  }
}
