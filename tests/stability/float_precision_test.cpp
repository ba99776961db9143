// Float over a long run: 100,000 steps of an undamped vibrating block,
// placed 0.15 m from the origin (the top of the paper's stack), in float
// and in double. Velocity Verlet conserves a shadow energy, so the energy
// must not drift; float adds round-off to every stretch, which the
// displacement form xi + (u_j - u_i) keeps at ulp(u) / h instead of
// ulp(|x|) / h (docs/model.md 4).
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3;

template <class T>
EnergyRecord vibrate(long long steps, Vec3d* centre_u = nullptr) {
  const Vec3d lo = Vec3d::Constant(0.15);
  Scene scene(h);
  scene.add_body(Box(lo, lo + Vec3d::Constant(4 * h)), Material{}, "block");
  SolverConfig cfg;
  cfg.quiet = true;
  Solver<Pmb<T>> s(scene, Pmb<T>::from_material(4.5e6, 1e9, Horizon(h)), cfg);
  s.set_time_step(0.5 * s.stable_dt());
  // Released from a non-uniform stretch (1e-3 at most): breathing and
  // bending modes, no rigid motion.
  const Vec3d c = lo + Vec3d::Constant(2 * h);
  s.set_displacement([&](const Vec3d& X) -> Vec3d {
    const Vec3d d = (X - c) / (2 * h);
    return 1e-3 * 2 * h * Vec3d(d.x() * (1 + d.y()), 0.5 * d.y(), -0.3 * d.z() * d.x());
  });
  const EnergyRecord r = record_energy(s, int(steps / 100), 100);
  if (centre_u) *centre_u = s.state().u.get(0);
  return r;
}

}  // namespace

// Every case here is long (thousands of steps of code the other tests run too):
// the sanitizer build does not build this file (tests/CMakeLists.txt).
TEST_SUITE_BEGIN("long");

TEST_CASE("float precision: 100,000 undamped steps 0.15 m from the origin; energy within 5 %, mean drift < 0.1 %, "
          "float's mean energy within 0.2 % of double's") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  Vec3d ud, uf;
  const EnergyRecord d = vibrate<double>(100000, &ud);
  const EnergyRecord f = vibrate<float>(100000, &uf);
  MESSAGE("double: E within " << d.spread() << " of E0, mean drift " << d.drift() << " (first vs last 10,000 steps)");
  MESSAGE("float:  E within " << f.spread() << " of E0, mean drift " << f.drift() << "; final E float / double - 1 = "
                              << f.late / d.late - 1 << ", corner displacement difference "
                              << (uf - ud).norm() / ud.norm());
  // Measured: spread 3.5 % in both (the shadow-energy offset of the
  // block's highest modes at dt = dt_crit / 2), mean drift 1.5e-4 double,
  // 6.6e-4 float, final mean energies 5.6e-4 apart.
  CHECK(d.spread() < 0.05);
  CHECK(f.spread() < 0.05);
  CHECK(std::abs(d.drift()) < 1e-3);
  CHECK(std::abs(f.drift()) < 1e-3);
  CHECK(std::abs(f.late / d.late - 1) < 2e-3);
}

TEST_SUITE_END();
