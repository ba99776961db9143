// A body of one node: no bonds, no forces but gravity. Velocity Verlet is
// exact for a constant acceleration, so the node follows
// x = x0 + v0 t + g t^2 / 2 up to round-off.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>

using namespace pdem;
using namespace pdem::test;

TEST_CASE_TEMPLATE("single node: no bonds; free fall x = x0 + v0 t + g t^2/2 exactly up to round-off", T, double,
                   float) {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  constexpr double h = 1e-3;
  Scene scene(h);
  const Vec3d x0(0.1, 0.2, 0.3);
  add_lattice_points(scene, x0, {{0, 0, 0}}, Material{}, "node");
  SolverConfig cfg;
  cfg.quiet = true;
  cfg.dt = 1e-4;
  cfg.gravity = Vec3d(0.5, -1.0, -9.81);
  Solver<Pmb<T>> s(scene, Pmb<T>::from_material(4.5e6, 12.0, Horizon(h)), cfg);
  REQUIRE(s.num_nodes() == 1);
  CHECK(s.num_bonds() == 0);
  CHECK((s.state().X.get(0) - x0).norm() <= 2 * std::numeric_limits<T>::epsilon() * x0.norm());
  const Vec3d v0(0.3, -0.2, 0.5);
  s.set_velocity([&](const Vec3d&) { return v0; });
  const int n = 2000;
  double worst_u = 0.0, worst_v = 0.0;
  for (int k = 1; k <= n; ++k) {
    s.step();
    const double t = k * cfg.dt;
    const Vec3d u = v0 * t + 0.5 * cfg.gravity * t * t;
    const Vec3d v = v0 + cfg.gravity * t;
    worst_u = std::max(worst_u, (s.state().u.get(0) - u).norm() / u.norm());
    worst_v = std::max(worst_v, (s.state().v.get(0) - v).norm() / v.norm());
  }
  // Round-off of n additions: at most n ulps of the result.
  const double eps = std::numeric_limits<T>::epsilon();
  MESSAGE("largest relative error over " << n << " steps: u " << worst_u << ", v " << worst_v << " (" << worst_u / eps
                                         << " and " << worst_v / eps << " epsilon)");
  CHECK(worst_u < n * eps);
  CHECK(worst_v < n * eps);
  const Diagnostics d = s.diagnostics();
  CHECK(d.elastic == 0.0);
  CHECK(d.bonds == 0);
  CHECK(s.damage()[0] == T(0));
  CHECK(s.stress()[0][0] == T(0));
}
