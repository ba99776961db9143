// Energy conservation (docs/model.md 4): velocity Verlet is symplectic, so an
// undamped elastic body keeps kinetic + elastic energy constant up to an
// O(dt^2) bounded oscillation, with no secular drift.
#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

namespace {

constexpr double E = 4.5e6, h = 1e-3;

// A 1000-node body runs many short steps: with OpenMP each step pays ~8
// barriers, which dominate when CTest runs executables side by side on two
// cores. These tests measure physics, so they run single-threaded; the
// thread-count independence of the results is tested in determinism_test.

struct Run {
  double e0 = 0;       // initial total energy [J]
  double max_rel = 0;  // largest |E - E0| / E0 seen: the bounded O(dt^2) oscillation
  double drift = 0;    // (mean E over the last tenth - mean over the first tenth) / E0: the secular drift
  double k0 = 0, kmin = 1e300;
};

// A 10 x 10 x 10 block with a smooth initial velocity field (a rigid rotation
// plus two standing-wave modes), free surfaces, no gravity, PMB with a
// critical stretch no bond reaches.
template <class T>
Run run(double dt_ratio, long long steps, bool pv, bool sc) {
  pdem::Scene s(h);
  const double L = 10 * h;
  s.add_body(pdem::Box(pdem::Vec3d::Zero(), pdem::Vec3d::Constant(L)), pdem::Material{});
  REQUIRE(s.num_nodes() == 1000);
  const pdem::Horizon hz(h, 3.0, pv);
  const pdem::Pmb<T> law(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 1e6, hz.delta());
  pdem::SolverConfig cfg;
  cfg.partial_volume = pv;
  cfg.surface_correction = sc;
  cfg.quiet = true;
  pdem::Solver<pdem::Pmb<T>> solver(s, law, cfg);
  solver.set_time_step(dt_ratio * solver.stable_dt());
  const double v0 = 0.05;  // [m/s]: strains ~ v0 / c ~ 1e-3
  const double k = std::numbers::pi / L;
  solver.set_velocity([&](const pdem::Vec3d& X) {
    const pdem::Vec3d r = X - pdem::Vec3d::Constant(0.5 * L);
    return pdem::Vec3d(v0 * std::sin(k * X.x()) - 20 * r.y(), v0 * std::cos(k * X.y()) * std::sin(k * X.z()) + 20 * r.x(),
                       0.5 * v0 * std::cos(2 * k * X.z()));
  });
  Run out;
  const auto d0 = solver.diagnostics();
  out.e0 = d0.kinetic + d0.elastic;
  out.k0 = d0.kinetic;
  // Sampled at fixed physical times (every 4 dt_crit); the slowest mode has
  // a period of ~20 dt_crit, so a window of a tenth of the run averages the
  // oscillation out.
  const long long every = std::lround(4.0 / dt_ratio), window = steps / 10;
  double first = 0, last = 0;
  long long nf = 0, nl = 0;
  for (long long n = every; n <= steps; n += every) {
    solver.run(every);
    const auto d = solver.diagnostics();
    const double e = d.kinetic + d.elastic;
    out.max_rel = std::max(out.max_rel, std::abs(e - out.e0) / out.e0);
    out.kmin = std::min(out.kmin, d.kinetic);
    if (n <= window) first += e, ++nf;
    if (n > steps - window) last += e, ++nl;
    REQUIRE(d.broken_bonds == 0);
  }
  out.drift = (last / double(nl) - first / double(nf)) / out.e0;
  return out;
}

}  // namespace

TEST_CASE_TEMPLATE("energy conservation: kinetic + elastic of an undamped body drifts < 1e-4 over 10,000 steps at "
                   "half the critical time step (symplectic Verlet)" * doctest::test_suite("long"),
                   T, float, double) {
  const pdem::test::ThreadCount one(1);
  const auto r = run<T>(0.5, 10000, false, false);
  MESSAGE("E0 = " << r.e0 << " J: drift over 10,000 steps " << r.drift << ", oscillation max |E - E0|/E0 = "
                  << r.max_rel << "; kinetic energy fell to " << r.kmin / r.k0
                  << " of its initial value (energy is exchanged)");
  CHECK(std::abs(r.drift) < 1e-4);
  // The O((omega dt)^2) oscillation of Verlet's energy stays bounded.
  CHECK(r.max_rel < 3e-3);
  // The test is not vacuous: a large share of the kinetic energy becomes elastic.
  CHECK(r.kmin / r.k0 < 0.98);
}

TEST_CASE("energy conservation holds with partial volume and surface correction (symmetric bond weights)") {
  const pdem::test::ThreadCount one(1);
  const auto r = run<double>(0.5, 2000, true, true);
  MESSAGE("partial volume + surface correction: drift " << r.drift << ", oscillation " << r.max_rel);
  CHECK(std::abs(r.drift) < 1e-4);
  CHECK(r.max_rel < 3e-3);
}

TEST_CASE("energy oscillation of velocity Verlet is second order in dt (halving dt divides it by ~4)") {
  const pdem::test::ThreadCount one(1);
  // Same physical time, dt ratio 0.4 and 0.2 of the estimate.
  const auto a = run<double>(0.4, 1000, false, false);
  const auto b = run<double>(0.2, 2000, false, false);
  const double order = std::log2(a.max_rel / b.max_rel);
  MESSAGE("max energy error " << a.max_rel << " at dt/dt_crit = 0.4, " << b.max_rel << " at 0.2: order " << order);
  CHECK(order > 1.7);
  CHECK(order < 2.3);
}
