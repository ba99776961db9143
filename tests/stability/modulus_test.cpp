// Young's modulus from 1e3 to 1e11 Pa. Bond-based PD has no other
// stiffness scale: c is proportional to E, so the stable estimate
// sqrt(2 rho / sum_j V_j c / |xi|) scales as 1/sqrt(E), and with velocities
// scaled by sqrt(E) (the same strains) the run in steps is the same
// dimensionless problem: its relative energy history must not depend on E.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3;

template <class T>
struct Run {
  double dt_crit = 0.0;
  std::vector<double> energy;  // E(t) / E0 every 10 steps
  bool finite = false;
};

template <class T>
Run<T> run(double E) {
  Scene scene(h);
  Material mat;
  mat.E = E;
  scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(6 * h)), mat, "block");
  SolverConfig cfg;
  cfg.quiet = true;
  Solver<Pmb<T>> s(scene, Pmb<T>::from_material(E, 1e9 * E, Horizon(h)), cfg);
  Run<T> r;
  r.dt_crit = s.stable_dt();
  s.set_time_step(0.9 * r.dt_crit);
  random_velocity(s, 2e-3 * std::sqrt(E / 4.5e6));
  const double e0 = mechanical_energy(s);
  for (int k = 0; k < 200; ++k) {
    s.run(10);
    r.energy.push_back(mechanical_energy(s) / e0);
  }
  r.finite = all_finite(s);
  return r;
}

}  // namespace

// Every case here is long (thousands of steps of code the other tests run too):
// the sanitizer build does not build this file (tests/CMakeLists.txt).
TEST_SUITE_BEGIN("long");

TEST_CASE_TEMPLATE("modulus 1e3 to 1e11 Pa: dt_crit sqrt(E) constant; at 0.9 dt_crit energy bounded (10 %) and the "
                   "relative energy history independent of E",
                   T, double, float) {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  const auto ref = run<T>(1e7);
  const double k_ref = ref.dt_crit * std::sqrt(1e7);
  for (double E : {1e3, 1e5, 1e7, 1e9, 1e11}) {
    CAPTURE(E);
    const auto r = run<T>(E);
    double lo = 1e300, hi = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < r.energy.size(); ++k) {
      lo = std::min(lo, r.energy[k]);
      hi = std::max(hi, r.energy[k]);
      diff = std::max(diff, std::abs(r.energy[k] - ref.energy[k]));
    }
    MESSAGE("E = " << E << " Pa: dt_crit = " << r.dt_crit << " s, dt_crit sqrt(E) / reference - 1 = "
                   << r.dt_crit * std::sqrt(E) / k_ref - 1 << "; energy in [" << lo << ", " << hi
                   << "] E0 over 2000 steps, largest difference to the E = 1e7 history " << diff);
    CHECK(r.finite);
    // Float stores c rounded (1e-8 of dt measured) and rounds every
    // stretch: measured history differences 6e-12 in double, 5e-3 in float.
    const bool dbl = std::is_same_v<T, double>;
    CHECK(r.dt_crit * std::sqrt(E) == doctest::Approx(k_ref).epsilon(dbl ? 1e-12 : 1e-6));
    CHECK(hi < 1.10);
    CHECK(lo > 0.90);
    CHECK(diff < (dbl ? 1e-9 : 2e-2));
  }
}

TEST_SUITE_END();
