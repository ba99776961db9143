// A body of two nodes: one bond, a harmonic oscillator with a closed-form
// frequency. The force on i is V_i V_j c s M with s = x / |xi| for the
// relative coordinate x = |y_j - y_i| - |xi|, so with the reduced mass m/2
// (m = rho V): (m/2) x'' = -(V^2 c / |xi|) x, omega^2 = 2 V^2 c / (m |xi|)
// = 2 V c / (rho |xi|). The motion stays on the bond axis, so the
// oscillator is exactly linear at any amplitude.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3, E = 4.5e6, rho = 1900.0;

template <class T>
struct Pair {
  Scene scene{h};
  Pair() { add_lattice_points(scene, {0.01, 0.02, 0.03}, {{0, 0, 0}, {1, 0, 0}}, Material{}, "pair"); }
  Pmb<T> law() const { return Pmb<T>::from_material(E, 1e9, Horizon(h)); }
  // omega of the bond, from the law's micromodulus [rad/s].
  double omega() const { return std::sqrt(2.0 * h * h * h * double(law().c) / (rho * h)); }
  Solver<Pmb<T>> make(double dt, double stretch) const {
    SolverConfig cfg;
    cfg.quiet = true;
    cfg.dt = dt;
    Solver<Pmb<T>> s(scene, law(), cfg);
    s.state().u.x[0] = T(-0.5 * stretch * h);
    s.state().u.x[1] = T(0.5 * stretch * h);
    return s;
  }
};

template <class S>
double relative(const S& s) {
  return double(s.state().u.x[1]) - double(s.state().u.x[0]);
}

}  // namespace

TEST_CASE_TEMPLATE("two nodes: one bond each way; the stable estimate is exact, omega dt_crit = 2 (Verlet's limit)", T,
                   double, float) {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  const Pair<T> p;
  const auto s = p.make(0.0, 0.0);
  REQUIRE(s.num_nodes() == 2);
  CHECK(s.num_bonds() == 2);
  CHECK(s.stable_dt() * p.omega() == doctest::Approx(2.0).epsilon(1e-6));
}

TEST_CASE_TEMPLATE("two nodes: harmonic oscillation at omega^2 = 2 V c / (rho |xi|), period within 0.5 %", T, double,
                   float) {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  const Pair<T> p;
  const double period = 2 * std::numbers::pi / p.omega();
  const int per = 200;  // steps per period
  auto s = p.make(period / per, 0.01);
  const double a0 = relative(s);
  // Upward zero crossings of the relative coordinate, interpolated linearly.
  std::vector<double> up;
  double prev = a0, amax = 0.0, emax = 0.0, emin = 1e300;
  const double e0 = mechanical_energy(s);
  for (int k = 1; k <= 20 * per; ++k) {
    s.step();
    const double x = relative(s);
    if (prev < 0.0 && x >= 0.0) up.push_back(s.time() - s.dt() * x / (x - prev));
    prev = x;
    amax = std::max(amax, std::abs(x));
    const double e = mechanical_energy(s);
    emax = std::max(emax, e);
    emin = std::min(emin, e);
  }
  REQUIRE(up.size() >= 19);
  const double measured = (up.back() - up.front()) / double(up.size() - 1);
  // Verlet's own frequency: cos(omega_n dt) = 1 - (omega dt)^2 / 2.
  const double wdt = p.omega() * s.dt();
  const double verlet = 2 * std::numbers::pi * s.dt() / std::acos(1 - 0.5 * wdt * wdt);
  MESSAGE("period: measured " << measured << " s, analytic " << period << " s (error "
                              << (measured / period - 1) << "), Verlet's discrete period " << verlet
                              << " s; amplitude " << amax / a0 << " a0, energy in [" << emin / e0 << ", " << emax / e0
                              << "] E0");
  CHECK(std::abs(measured / period - 1) < 0.005);
  CHECK(std::abs(measured / verlet - 1) < (std::is_same_v<T, double> ? 1e-6 : 1e-4));
  CHECK(amax / std::abs(a0) < 1.0 + 1e-3);
  CHECK(emax / e0 - 1 < 1e-3);
  CHECK(1 - emin / e0 < 1e-3);
  // The motion stays on the bond axis.
  CHECK(s.state().u.y[0] == T(0));
  CHECK(s.state().u.z[1] == T(0));
}

TEST_CASE_TEMPLATE("two nodes: stable at 0.99 dt_crit for 5000 steps; at 1.01 dt_crit the watchdog stops the run", T,
                   double, float) {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  const Pair<T> p;
  const double dtc = p.make(0.0, 0.0).stable_dt();
  {
    auto s = p.make(0.99 * dtc, 0.01);
    double amax = 0.0;
    for (int k = 0; k < 5000; ++k) {
      s.step();
      amax = std::max(amax, std::abs(relative(s)));
    }
    // Near the limit Verlet's amplitude of x is a0 / sqrt(1 - (omega dt / 2)^2) at most.
    const double bound = 0.01 * h / std::sqrt(1 - 0.99 * 0.99);
    MESSAGE("0.99 dt_crit: largest |x| " << amax / (0.01 * h) << " a0 (Verlet's bound " << bound / (0.01 * h) << ")");
    CHECK(amax <= bound * 1.001);
  }
  auto s = p.make(1.01 * dtc, 0.01);
  bool thrown = false;
  try {
    s.run(5000);
  } catch (const NonFiniteError& e) {
    thrown = true;
    const std::string w = e.what();
    MESSAGE("1.01 dt_crit: " << w);
    CHECK(w.find("step " + std::to_string(e.step())) != std::string::npos);
    CHECK(w.find("node " + std::to_string(e.node())) != std::string::npos);
    CHECK(e.step() < 1000);
  }
  CHECK(thrown);
}
