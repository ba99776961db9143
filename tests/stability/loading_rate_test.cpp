// Loading rate from the paper's 0.001 m/s up to 100 times faster, on a
// small bilinear-softening bar pulled to rupture: no rate may produce a
// non-finite state, damage stays in [0, 1] (docs/model.md 2.2: d is a clipped
// maximum, phi a volume fraction) and never decreases.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3, L = 16 * h;

struct Outcome {
  bool finite = true, bounded = true, monotone = true;
  float dmin = 1, dmax = 0;
  double phi_max = 0, peak = 0, final_force = 0;
  long long steps = 0, broken = 0;
};

// One end held, the other pulled along x at `rate` [m/s] until it has
// moved 1 mm (6 % of L, several times the stretch sc = 0.2 across one
// horizon: the bar ruptures). Paper material (E = 4.5 MPa, sigma_u = 18 kPa,
// Gf = 12 J/m^2), dt = 0.8 of the stable estimate.
Outcome pull(double rate) {
  using Law = BilinearSoftening<double>;
  Scene scene(h);
  scene.add_body(Box(Vec3d::Zero(), Vec3d(L, 4 * h, 4 * h)), Material{}, "bar");
  SolverConfig cfg;
  cfg.quiet = true;
  Solver<Law> s(scene, Law::from_material(4.5e6, 18e3, 12.0, Horizon(h), SofteningRule::energy_equivalent), cfg);
  const auto held = s.select([](const Vec3d& X) { return X.x() < 2 * h; });
  const auto pulled = s.select([](const Vec3d& X) { return X.x() > L - 2 * h; });
  s.prescribe_velocity(held, Vec3d::Zero());
  s.prescribe_velocity(pulled, Vec3d(rate, 0, 0));
  Outcome o;
  o.steps = (long long)std::ceil(1e-3 / rate / s.dt());
  const long long every = std::max<long long>(1, o.steps / 200);
  std::vector<float> last(s.num_bonds(), 0.0f);
  for (long long k = 0; k < o.steps; k += every) {
    s.run(every);
    o.peak = std::max(o.peak, -s.total_force(pulled).x());  // tension the grip carries
    const auto& d = s.bond_history();
    for (std::size_t b = 0; b < d.size(); ++b) {
      o.dmin = std::min(o.dmin, d[b]);
      o.dmax = std::max(o.dmax, d[b]);
      o.monotone = o.monotone && d[b] >= last[b];
      last[b] = d[b];
    }
    for (auto phi : s.damage()) {
      o.bounded = o.bounded && phi >= 0.0 && phi <= 1.0;
      o.phi_max = std::max(o.phi_max, double(phi));
    }
    o.finite = o.finite && all_finite(s);
  }
  o.final_force = -s.total_force(pulled).x();
  o.broken = s.diagnostics().broken_bonds;
  return o;
}

}  // namespace

// Every case here is long (thousands of steps of code the other tests run too):
// the sanitizer build does not build this file (tests/CMakeLists.txt).
TEST_SUITE_BEGIN("long");

TEST_CASE("loading rate 1, 10 and 100 times the paper's 0.001 m/s: bar pulled to rupture, no NaN, damage in [0, 1] "
          "and irreversible") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  for (double rate : {1e-3, 1e-2, 1e-1}) {
    CAPTURE(rate);
    const Outcome o = pull(rate);
    MESSAGE("rate " << rate << " m/s (" << rate / 1e-3 << " x paper): " << o.steps << " steps, peak tension " << o.peak
                    << " N, final tension " << o.final_force << " N, bond damage in [" << o.dmin << ", " << o.dmax
                    << "], node damage up to " << o.phi_max << ", " << o.broken << " broken bonds");
    CHECK(o.finite);
    CHECK(o.bounded);
    CHECK(o.monotone);
    CHECK(o.dmin >= 0.0f);
    CHECK(o.dmax <= 1.0f);
    CHECK(o.broken > 0);  // it did rupture: the bounds were exercised
    CHECK(o.peak > 0.0);
    // Quasi-static rates: the peak is the strength sigma_u A of the section
    // (measured 7 % above it at every rate: the lattice's free faces), and
    // after rupture the grip carries nothing. At 100 x the broken-off end
    // still rings (measured: 0.17 N of 0.31 N when the grip stops).
    CHECK(o.peak == doctest::Approx(18e3 * 16 * h * h).epsilon(0.15));
    if (rate <= 1e-2) CHECK(std::abs(o.final_force) < 0.1 * o.peak);
  }
}

TEST_SUITE_END();
