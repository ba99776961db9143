// Stability of explicit integration (docs/model.md 4): the Silling & Askari
// (2005) estimate dt_crit = min_i sqrt(2 rho / sum_j V_j c / |xi|) must be
// conservative. Below it the energy stays bounded; above the true limit the
// watchdog stops the run naming the step and the node. The test bisects
// where instability begins and compares it with the limit 2 / omega_max of
// velocity Verlet computed from the lattice's dispersion relation.
#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <Eigen/Eigenvalues>
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

namespace {

constexpr double E = 4.5e6, h = 1e-3;

// A 1000-node body runs many short steps: with OpenMP each step pays ~8
// barriers, which dominate when CTest runs executables side by side on two
// cores. These tests measure physics, so they run single-threaded; the
// thread-count independence of the results is tested in determinism_test.

// omega_max of an infinite m = 3 lattice, in units where rho = c V = h = 1:
// omega^2(k) = max eig sum_j (1 - cos k.xi) xi xi^T / |xi|^3 (linearised
// bond-based PD). Verlet is stable for dt < 2 / omega_max; the estimate
// assumes omega_max^2 = 2 sum_j 1/|xi|. Returns dt_true / dt_estimate.
double lattice_ratio() {
  double s = 0, lmax = 0;
  std::vector<Eigen::Vector3d> xi;
  for (int a = -3; a <= 3; ++a)
    for (int b = -3; b <= 3; ++b)
      for (int c = -3; c <= 3; ++c)
        if (a * a + b * b + c * c > 0 && a * a + b * b + c * c <= 9) xi.emplace_back(a, b, c);
  for (const auto& x : xi) s += 1 / x.norm();
  const int n = 24;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= i; ++j)
      for (int k = 0; k <= j; ++k) {  // the cubic symmetry reduces the zone to kx >= ky >= kz >= 0
        const Eigen::Vector3d kv(std::numbers::pi * i / n, std::numbers::pi * j / n, std::numbers::pi * k / n);
        Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
        for (const auto& x : xi) K += (1 - std::cos(kv.dot(x))) / std::pow(x.norm(), 3) * x * x.transpose();
        lmax = std::max(lmax, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(K).eigenvalues()[2]);
      }
  return std::sqrt(2 * s / lmax);
}

// A free 10 x 10 x 10 block with small random initial velocities (every
// mode excited), PMB that never breaks.
template <class T>
struct Block {
  pdem::Scene scene{h};
  Block() { scene.add_body(pdem::Box(pdem::Vec3d::Zero(), pdem::Vec3d::Constant(10 * h)), pdem::Material{}, "block"); }
  pdem::Solver<pdem::Pmb<T>> make(double ratio) const {
    const pdem::Horizon hz(h);
    pdem::SolverConfig cfg;
    cfg.quiet = true;
    pdem::Solver<pdem::Pmb<T>> s(scene, pdem::Pmb<T>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 1e6, hz.delta()),
                                 cfg);
    s.set_time_step(ratio * s.stable_dt());
    unsigned long long x = 42;
    auto rnd = [&] {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      return double(x >> 11) / double(1ULL << 53) - 0.5;
    };
    // Explicit return type: an Eigen expression returned by value would
    // dangle. Components drawn in a fixed order.
    s.set_velocity([&](const pdem::Vec3d&) -> pdem::Vec3d {
      const double vx = rnd(), vy = rnd(), vz = rnd();
      return 2e-3 * pdem::Vec3d(vx, vy, vz);
    });
    return s;
  }
  // Runs up to `steps`; true when the watchdog stopped the run.
  bool unstable(double ratio, long long steps, long long* at = nullptr) const {
    auto s = make(ratio);
    try {
      s.run(steps);
    } catch (const pdem::NonFiniteError& e) {
      if (at) *at = e.step();
      return true;
    }
    return false;
  }
};

}  // namespace

// Every case here is long (thousands of steps of code the other tests run too):
// the sanitizer build does not build this file (tests/CMakeLists.txt).
TEST_SUITE_BEGIN("long");

TEST_CASE_TEMPLATE("stability: energy stays bounded for 10,000 steps at 0.9 of the estimated critical step", T, float,
                   double) {
  const pdem::test::ThreadCount one(1);
  const Block<T> b;
  auto s = b.make(0.9);
  const auto d0 = s.diagnostics();
  const double e0 = d0.kinetic + d0.elastic;
  double emax = 0, emin = 1e300, early = 0, late = 0;
  for (int k = 1; k <= 100; ++k) {
    s.run(100);
    const auto d = s.diagnostics();
    const double e = d.kinetic + d.elastic;
    emax = std::max(emax, e);
    emin = std::min(emin, e);
    if (k <= 10) early += e / 10;
    if (k > 90) late += e / 10;
  }
  MESSAGE("dt = 0.9 dt_crit: E in [" << emin / e0 << ", " << emax / e0 << "] E0 over 10,000 steps; mean of the last "
                                     "1000 steps / mean of the first 1000: "
                                     << late / early);
  // Random velocities put energy into the highest modes, whose measured
  // Verlet energy is offset from the conserved shadow energy by
  // O((omega dt)^2) (here ~5 %): bounded, and without growth.
  CHECK(emax / e0 < 1.2);
  CHECK(emin / e0 > 0.8);
  // Float's rounding acts as a weak random forcing of the top modes (+1 %
  // over 10,000 steps measured); double has no measurable growth.
  CHECK(std::abs(late / early - 1) < (std::is_same_v<T, float> ? 0.02 : 0.003));
}

TEST_CASE("stability: instability begins above the estimate (conservative), near Verlet's lattice limit 2/omega_max; "
          "the watchdog names step and node") {
  const pdem::test::ThreadCount one(1);
  const Block<double> b;
  const double theory = lattice_ratio();
  {
    // The estimate itself, for the interior node that limits it (full family):
    // sqrt(2 rho / (c V sum_j 1/|xi|)).
    const auto s = b.make(1.0);
    double inv = 0;
    pdem::Horizon(h).for_each_interior_bond(
        [&](double x, double y, double z, double) { inv += 1 / std::sqrt(x * x + y * y + z * z); });
    const double c = double(s.laws()[0].c);
    CHECK(s.stable_dt() == doctest::Approx(std::sqrt(2 * 1900.0 / (c * h * h * h * inv))).epsilon(1e-12));
    CHECK(s.horizon().interior_bonds() == 122);
  }
  // Bracket, then bisect the dt ratio at which a 2000-step run blows up.
  REQUIRE_FALSE(b.unstable(1.0, 2000));
  REQUIRE(b.unstable(4.0, 2000));
  double lo = 1.0, hi = 4.0;
  while (hi - lo > 5e-3) {
    const double mid = 0.5 * (lo + hi);
    (b.unstable(mid, 2000) ? hi : lo) = mid;
  }
  MESSAGE("instability begins at dt / dt_crit = " << 0.5 * (lo + hi) << " (the estimate is conservative by that factor); "
                                                  << "infinite-lattice Verlet limit 2/omega_max = " << theory
                                                  << " dt_crit");
  CHECK(lo > 1.0);
  // A finite body has no higher frequency than the infinite lattice (its
  // stiffness is the lattice's minus the missing surface bonds, a positive
  // semi-definite difference), so it cannot go unstable below 2/omega_max;
  // its interior modes come close to that limit.
  CHECK(lo >= theory * 0.995);
  CHECK(hi <= theory * 1.1);

  // Well above the limit: a clear stop naming the step and the node.
  auto s = b.make(2.0 * hi);
  bool thrown = false;
  try {
    s.run(2000);
  } catch (const pdem::NonFiniteError& e) {
    thrown = true;
    const std::string w = e.what();
    MESSAGE(w);
    CHECK(e.step() > 0);
    CHECK(e.step() < 2000);
    CHECK(e.node() >= 0);
    CHECK(e.node() < (long long)s.num_nodes());
    CHECK(w.find("step " + std::to_string(e.step())) != std::string::npos);
    CHECK(w.find("node " + std::to_string(e.node())) != std::string::npos);
    CHECK(w.find("block") != std::string::npos);
    CHECK(w.find("dt") != std::string::npos);
  }
  CHECK(thrown);
}

TEST_SUITE_END();
