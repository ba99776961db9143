// Time step from 0.1 to 0.95 of the Silling & Askari (2005) estimate:
// velocity Verlet conserves a shadow energy, so the mechanical energy of an
// undamped body stays within O((omega dt)^2) of its initial value and does
// not grow. Far above the estimate the watchdog stops the run, naming the
// step and the node.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3, E = 4.5e6;

// A free 8 x 8 x 8 block, PMB that never breaks, random velocities (all
// modes, up to the highest, excited): the hardest case for the time step.
template <class T>
Solver<Pmb<T>> block(double ratio) {
  Scene scene(h);
  scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(8 * h)), Material{}, "block");
  SolverConfig cfg;
  cfg.quiet = true;
  Solver<Pmb<T>> s(scene, Pmb<T>::from_material(E, 1e9, Horizon(h)), cfg);
  s.set_time_step(ratio * s.stable_dt());
  random_velocity(s, 2e-3);
  return s;
}

}  // namespace

TEST_CASE_TEMPLATE("time step 0.1 to 0.95 of the stable estimate: energy bounded (within 10 %) and not growing "
                   "(mean drift < 0.2 % double, < 1 % float) over 3000 steps" * doctest::test_suite("long"),
                   T, double, float) {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  for (double ratio : {0.1, 0.3, 0.5, 0.7, 0.9, 0.95}) {
    auto s = block<T>(ratio);
    const EnergyRecord r = record_energy(s, 100, 30);
    MESSAGE("dt = " << ratio << " dt_crit: E within " << r.spread() << " of E0, mean drift " << r.drift()
                    << " (first vs last 300 steps)");
    CHECK(all_finite(s));
    CHECK(r.spread() < 0.10);
    // Measured: spread 0.08 % at 0.1 to 6.3 % at 0.95 (the O((omega dt)^2)
    // offset of the shadow energy); drift < 0.08 % in double, < 0.35 % in
    // float (stretch round-off, ulp(h) / h against strains of 4e-5).
    CHECK(std::abs(r.drift()) < (std::is_same_v<T, double> ? 0.002 : 0.01));
  }
}

TEST_CASE("time step 3 times the stable estimate (above the lattice's true limit): the watchdog stops with "
          "NonFiniteError naming the step and the node") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  auto s = block<double>(3.0);
  bool thrown = false;
  try {
    s.run(3000);
  } catch (const NonFiniteError& e) {
    thrown = true;
    const std::string w = e.what();
    MESSAGE(w);
    CHECK(e.step() > 0);
    CHECK(e.node() >= 0);
    CHECK(e.node() < (long long)s.num_nodes());
    CHECK(w.find("step " + std::to_string(e.step())) != std::string::npos);
    CHECK(w.find("node " + std::to_string(e.node())) != std::string::npos);
    CHECK(w.find("ratio 3") != std::string::npos);
  }
  CHECK(thrown);
}
