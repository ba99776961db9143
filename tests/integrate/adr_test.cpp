// Adaptive dynamic relaxation (Kilic & Madenci 2010): converges to static
// solutions known in closed form (affine fields, which a full peridynamic
// family carries exactly), far faster than explicit dynamics, and
// bitwise identical for any thread count.
#include "../thread_count.hpp"

#include <doctest/doctest.h>

#include <pdem/pdem.hpp>

#include <cmath>
#include <cstring>
#include <vector>

namespace {

using Adr = pdem::AdaptiveDynamicRelaxation;
template <class T>
using AdrSolver = pdem::Solver<pdem::Pmb<T>, pdem::NoContact, pdem::CellListSearch, Adr>;
template <class T>
using VvSolver = pdem::Solver<pdem::Pmb<T>>;

constexpr double h = 1e-3;    // [m]
constexpr double eps = 1e-3;  // prescribed strain [-]

// A bar of nx x 4 x 4 nodes along x, lateral dofs held (uniaxial strain).
// Its end layers, one horizon thick, are prescribed the affine field
// u_x = eps X: the held end near X = 0 barely moves, the other end is
// displaced by eps L. Every free node has a family symmetric under
// xi_x -> -xi_x, so u_x = eps X is the exact static solution of the
// nonlinear discrete problem: the interior strain field is uniform and the
// displacement linear.
template <class S>
void load_bar(S& s, double L) {
  const double d = 3 * h;
  s.prescribe_velocity(s.select([](const pdem::Vec3d&) { return true; }), pdem::Vec3d::Zero(),
                       pdem::dof_y | pdem::dof_z);
  const auto ends = s.select([&](const pdem::Vec3d& X) { return X.x() < d || X.x() > L - d; });
  s.prescribe_velocity(ends, pdem::Vec3d::Zero(), pdem::dof_x);
  using T = typename S::scalar_type;
  for (pdem::index_t i : ends.nodes) s.state().u.x[std::size_t(i)] = T(eps * double(s.state().X.x[std::size_t(i)]));
}

template <class S>
double bar_error(const S& s, double L) {
  double e = 0.0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    e = std::max(e, std::abs(double(s.state().u.x[i]) - eps * double(s.state().X.x[i])));
  return e / (eps * L);
}

pdem::Scene bar_scene(int nx, int ny) {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box({0, 0, 0}, {nx * h, ny * h, ny * h}), pdem::Material{}, "bar");
  return scene;
}

template <class T>
pdem::Pmb<T> law() {
  return pdem::Pmb<T>::from_material(4.5e6, 1e6, pdem::Horizon(h));  // G0 large: no bond breaks
}

// Iterations until the error drops below tol (or -1 after max_it).
template <class S>
long long iterate_to(S& s, double L, double tol, long long max_it) {
  for (long long k = 1; k <= max_it; ++k) {
    s.step();
    if (bar_error(s, L) < tol) return k;
  }
  return -1;
}

// One OpenMP thread for the scope: these bars have 640 nodes, where a
// fork-join per loop costs more than the loop (and spinning team threads
// crawl on an oversubscribed machine). The thread test sets its own counts.

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST_CASE_TEMPLATE("ADR: bar held at one end, displaced at the other, reaches the linear static field u = eps X", T,
                   double, float) {
  const pdem::test::ThreadCount one_thread(1);
  const int nx = 40;
  const double L = nx * h;
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  AdrSolver<T> s(bar_scene(nx, 4), law<T>(), cfg);
  load_bar(s, L);
  // Measured: 187 iterations to 1e-6 in double (safety 1.25); float stops
  // at its stretch round-off, ~1e-4 of eps L.
  const double tol = std::is_same_v<T, double> ? 1e-6 : 1e-3;
  const long long it = iterate_to(s, L, tol, 2000);
  MESSAGE("ADR iterations to " << tol << ": " << it << ", damping c_n = " << s.integrator().damping());
  REQUIRE(it > 0);
  CHECK(it < (std::is_same_v<T, double> ? 250 : 150));
  // Converged further: the residual falls to round-off, the field stays.
  s.run(300);
  CHECK(bar_error(s, L) < (std::is_same_v<T, double> ? 1e-9 : 1e-3));
}

TEST_CASE("ADR: converges where undamped explicit dynamics (velocity Verlet, same bar) keeps oscillating") {
  const pdem::test::ThreadCount one_thread(1);
  const int nx = 40;
  const double L = nx * h;
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  AdrSolver<double> a(bar_scene(nx, 4), law<double>(), cfg);
  load_bar(a, L);
  const long long n_adr = iterate_to(a, L, 1e-6, 2000);
  REQUIRE(n_adr > 0);
  VvSolver<double> v(bar_scene(nx, 4), law<double>(), cfg);  // dt = 0.8 stable estimate
  load_bar(v, L);
  // Lowest mode of the bar: fixed-fixed over L - 5h at the P-wave speed
  // sqrt(1.2 E / rho); its period in steps.
  const double period = 2.0 * (L - 5 * h) / std::sqrt(1.2 * 4.5e6 / 1900.0) / v.dt();
  double late = 0.0;
  for (long long k = 1; k <= 10 * n_adr; ++k) {
    v.step();
    if (k > 9 * n_adr) late = std::max(late, bar_error(v, L));
  }
  MESSAGE("ADR: " << n_adr << " iterations to 1e-6; velocity Verlet after " << 10 * n_adr
                  << " steps (lowest period " << period << " steps): error still " << late);
  // Energy is conserved without damping: the error never decays.
  CHECK(late > 0.1);
}

TEST_CASE("ADR: general homogeneous deformation u = A X of a block (stretch + shear, all dofs free inside)") {
  const pdem::test::ThreadCount one_thread(1);
  // Boundary shell one horizon thick prescribed with u = A X; the 6^3
  // interior nodes start at rest at u = 0 and must reach A X.
  const int n = 12;
  pdem::Scene scene(h);
  scene.add_body(pdem::Box({0, 0, 0}, {n * h, n * h, n * h}), pdem::Material{}, "block");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  AdrSolver<double> s(scene, law<double>(), cfg);
  Eigen::Matrix3d A;
  A << 1.0e-3, 0.4e-3, 0.0, 0.2e-3, -0.5e-3, 0.3e-3, 0.0, 0.1e-3, 0.8e-3;
  const double lo = 3 * h, hi = (n - 3) * h;
  const auto shell = s.select([&](const pdem::Vec3d& X) { return (X.array() < lo).any() || (X.array() > hi).any(); });
  s.prescribe_velocity(shell, pdem::Vec3d::Zero());
  for (pdem::index_t i : shell.nodes) s.state().u.set(std::size_t(i), A * s.state().X.get(std::size_t(i)));
  auto error = [&] {
    double e = 0.0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i)
      e = std::max(e, (s.state().u.get(i) - A * s.state().X.get(i)).norm());
    return e / (A.norm() * n * h);
  };
  long long it = -1;
  for (long long k = 1; k <= 2000; ++k) {
    s.step();
    if (error() < 1e-6) {
      it = k;
      break;
    }
  }
  MESSAGE("block u = A X: " << it << " iterations to 1e-6");
  REQUIRE(it > 0);
  CHECK(it < 200);
}

TEST_CASE("ADR: bitwise identical for 1 and 2 threads (c_n summed in fixed blocks)") {
  const int nx = 80;  // 80 x 6 x 6 = 2880 nodes: three summation blocks
  const double L = nx * h;
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  auto run = [&](int threads) {
    const pdem::test::ThreadCount tc(threads);
    AdrSolver<double> s(bar_scene(nx, 6), law<double>(), cfg);
    load_bar(s, L);
    std::vector<double> c;
    for (int k = 0; k < 150; ++k) {
      s.step();
      c.push_back(s.integrator().damping());
    }
    return std::make_pair(s.state().u, c);
  };
  const auto one = run(1);
  const auto two = run(2);
  REQUIRE(one.second.size() == two.second.size());
  CHECK(same_bits(one.second, two.second));
  for (int c = 0; c < 3; ++c) CHECK(same_bits(one.first[c], two.first[c]));
  CHECK(one.second.back() > 0.0);
}

TEST_CASE("ADR: free dofs do not depend on the solver's dt, which neither warns nor is refused above the explicit limit") {
  const pdem::test::ThreadCount one_thread(1);
  const int nx = 40;
  const double L = nx * h;
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.strict_dt = true;  // would throw for an explicit integrator
  AdrSolver<double> a(bar_scene(nx, 4), law<double>(), cfg);
  cfg.dt = 1000.0 * a.stable_dt();
  AdrSolver<double> b(bar_scene(nx, 4), law<double>(), cfg);  // no throw: ADR is unconditionally stable
  load_bar(a, L);
  load_bar(b, L);
  a.run(100);
  b.run(100);
  for (int c = 0; c < 3; ++c) CHECK(same_bits(a.state().u[c], b.state().u[c]));
  CHECK_THROWS_AS(VvSolver<double>(bar_scene(nx, 4), law<double>(), cfg), pdem::InvalidArgument);
  CHECK(AdrSolver<double>::integrator_unconditionally_stable);
  CHECK_FALSE(VvSolver<double>::integrator_unconditionally_stable);
}

TEST_CASE("ADR: prescribed velocities advance by v dt per iteration; gravity-free fixed dofs stay put") {
  const pdem::test::ThreadCount one_thread(1);
  const int nx = 20;
  const double L = nx * h;
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.dt = 1e-4;
  AdrSolver<double> s(bar_scene(nx, 4), law<double>(), cfg);
  const auto held = s.select([&](const pdem::Vec3d& X) { return X.x() < 3 * h; });
  const auto pulled = s.select([&](const pdem::Vec3d& X) { return X.x() > L - 3 * h; });
  s.prescribe_velocity(held, pdem::Vec3d::Zero());
  s.prescribe_velocity(pulled, pdem::Vec3d(0.01, 0, 0));
  s.run(50);
  for (pdem::index_t i : pulled.nodes) {
    CHECK(s.state().u.x[std::size_t(i)] == doctest::Approx(50 * 1e-4 * 0.01).epsilon(1e-12));
    CHECK(s.state().v.x[std::size_t(i)] == 0.01);
  }
  for (pdem::index_t i : held.nodes) CHECK(s.state().u.get(std::size_t(i)).norm() == 0.0);
  CHECK(s.integrator().iterations() == 50);
}

TEST_CASE("ADR: a safety factor below 1 and a scene without bonds are refused with the reason") {
  const pdem::test::ThreadCount one_thread(1);
  CHECK_THROWS_WITH_AS(Adr(0.5), doctest::Contains("below 1"), pdem::InvalidArgument);
  // The lattice is centred on the shape's box: of the 8 lattice points of
  // a 2h cube only the one below its centre is kept.
  pdem::Scene one(h);
  one.add_body(pdem::PredicateShape([](const pdem::Vec3d& X) { return (X.array() < h).all(); },
                                    pdem::Aabb{pdem::Vec3d::Zero(), pdem::Vec3d::Constant(2 * h)}),
               pdem::Material{}, "node");
  REQUIRE(one.num_nodes() == 1);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  CHECK_THROWS_WITH_AS(AdrSolver<double>(one, law<double>(), cfg), doctest::Contains("no static equilibrium"),
                       pdem::InvalidArgument);
}
