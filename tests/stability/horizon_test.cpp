// Horizon ratios m = delta / h = 2, 3, 4, 5: the families match a
// brute-force count over the lattice (interior nodes: the integer points
// of a ball of radius m, 32 / 122 / 256 / 514), the stable estimate is the
// closed form for the interior family, and at 0.9 of it the undamped
// energy stays bounded.
#include "stability_helpers.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace pdem;
using namespace pdem::test;

namespace {

constexpr double h = 1e-3, E = 4.5e6, rho = 1900.0;

// Lattice points (a, b, c) != 0 with a^2 + b^2 + c^2 <= m^2, in integers.
int ball_points(int m) {
  int n = 0;
  for (int a = -m; a <= m; ++a)
    for (int b = -m; b <= m; ++b)
      for (int c = -m; c <= m; ++c) n += (a * a + b * b + c * c <= m * m) ? 1 : 0;
  return n - 1;
}

// sum_j 1 / |xi_j| over the interior family, in units of 1/h.
double inverse_length_sum(int m) {
  double s = 0.0;
  for (int a = -m; a <= m; ++a)
    for (int b = -m; b <= m; ++b)
      for (int c = -m; c <= m; ++c) {
        const int r2 = a * a + b * b + c * c;
        if (r2 > 0 && r2 <= m * m) s += 1.0 / std::sqrt(double(r2));
      }
  return s;
}

}  // namespace

// Every case here is long (thousands of steps of code the other tests run too):
// the sanitizer build does not build this file (tests/CMakeLists.txt).
TEST_SUITE_BEGIN("long");

TEST_CASE("horizon m = 2 to 5: interior bond counts equal the lattice's ball count and every family an O(n^2) brute "
          "force; stable estimate = sqrt(2 rho / (c V sum 1/|xi|)); at 0.9 of it energy within 10 % and mean drift < 0.5 %") {
  const ThreadCount one_thread(1);  // small body: see stability_helpers.hpp
  const int expected[] = {32, 122, 256, 514};
  for (int m = 2; m <= 5; ++m) {
    CAPTURE(m);
    CHECK(ball_points(m) == expected[m - 2]);
    const int n = 2 * m + 2;  // the 2 x 2 x 2 central nodes have complete families
    Scene scene(h);
    scene.add_body(Box(Vec3d::Zero(), Vec3d::Constant(n * h)), Material{}, "block");
    SolverConfig cfg;
    cfg.quiet = true;
    cfg.m_ratio = m;
    const Horizon hz(h, m);
    Solver<Pmb<double>> s(scene, Pmb<double>::from_material(E, 1e9, hz), cfg);
    CHECK(hz.interior_bonds() == ball_points(m));

    // Every family against brute force; count the complete ones.
    const auto& st = s.state();
    const double d2 = std::pow(m * h * (1 + 1e-9), 2);
    long long total = 0;
    int complete = 0, mismatched = 0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      int count = 0;
      for (std::size_t j = 0; j < s.num_nodes(); ++j)
        if (j != i && (st.X.get(j) - st.X.get(i)).squaredNorm() <= d2) ++count;
      const auto row = s.families().row(i);
      mismatched += (int(row.size()) != count) ? 1 : 0;
      complete += (count == ball_points(m)) ? 1 : 0;
      total += count;
    }
    CHECK(mismatched == 0);
    CHECK(complete == 8);
    CHECK((long long)s.num_bonds() == total);

    // The interior node limits the step: the closed form over its family.
    const double c = double(s.laws()[0].c), V = h * h * h;
    CHECK(s.stable_dt() == doctest::Approx(std::sqrt(2 * rho * h / (c * V * inverse_length_sum(m)))).epsilon(1e-12));

    s.set_time_step(0.9 * s.stable_dt());
    random_velocity(s, 2e-3);
    const EnergyRecord r = record_energy(s, 200, 10);
    MESSAGE("m = " << m << ": " << s.horizon().interior_bonds() << " interior bonds, " << s.num_bonds()
                   << " bonds in the " << n << "^3 block, dt_crit " << s.stable_dt() << " s; at 0.9 dt_crit E within "
                   << r.spread() << " of E0, mean drift " << r.drift() << " over 2000 steps");
    CHECK(all_finite(s));
    CHECK(r.spread() < 0.10);
    CHECK(std::abs(r.drift()) < 0.005);
  }
}

TEST_SUITE_END();
