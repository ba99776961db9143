// The lattice bond loop has two variants that differ only in how they load
// the neighbours' displacements and volumes (Solver::bond_loads(): the
// vector loop's gathers, or scalar loads into lane buffers); each solver
// times both and keeps the faster, PDEM_BOND_LOADS forces one. The oracle:
// the same operations on the same lanes, so both variants must give bitwise
// the same states, for every law, scalar type, bond weighting and thread
// count. Built with -fno-math-errno (and -march=native under PDEM_NATIVE),
// as the benchmarks are, so that the vector loops are the ones compared.
#include <pdem/pdem.hpp>

#include <doctest/doctest.h>
#include <omp.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using pdem::Vec3d;
constexpr double E = 4.5e6, h = 1e-3;

// Sets PDEM_BOND_LOADS for one scope.
struct BondLoads {
  explicit BondLoads(const char* v) { set(v); }
  ~BondLoads() { set(nullptr); }
  BondLoads(const BondLoads&) = delete;
  BondLoads& operator=(const BondLoads&) = delete;
  static void set(const char* v) {
#if defined(_WIN32)
    _putenv_s("PDEM_BOND_LOADS", v ? v : "");
#else
    if (v) setenv("PDEM_BOND_LOADS", v, 1);
    else unsetenv("PDEM_BOND_LOADS");
#endif
  }
};

// A bar 16 x 8 x 8 h cut half-way through from one side, pulled apart at
// its ends fast enough that bonds soften and break within the run.
pdem::Scene notched_bar() {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d(16 * h, 8 * h, 8 * h)), pdem::Material{}, "bar");
  // Centre and half-edges: across the whole width, from below to mid-height.
  scene.add_precrack(pdem::Polygon::rectangle(Vec3d(8 * h, 4 * h, 0), Vec3d(0, 5 * h, 0), Vec3d(0, 0, 4 * h)));
  return scene;
}

template <class Law>
Law make_law(const pdem::Horizon& hz);
template <>
pdem::Pmb<float> make_law(const pdem::Horizon& hz) { return pdem::Pmb<float>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 0.01, hz.delta()); }
template <>
pdem::Pmb<double> make_law(const pdem::Horizon& hz) { return pdem::Pmb<double>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 0.01, hz.delta()); }
template <>
pdem::BilinearSoftening<float> make_law(const pdem::Horizon& hz) {
  return pdem::BilinearSoftening<float>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 0.004, 0.02, hz.delta());
}
template <>
pdem::BilinearSoftening<double> make_law(const pdem::Horizon& hz) {
  return pdem::BilinearSoftening<double>(pdem::micromodulus(E, hz, pdem::Calibration::lattice), 0.004, 0.02, hz.delta());
}

template <class Law>
struct Result {
  using T = typename Law::scalar_type;
  std::vector<T> ux, fx, fy, fz;
  std::vector<typename Law::history_type> hist;
  std::string loads;
  long long broken = 0;
};

template <class Law>
Result<Law> run(const char* loads, bool weighted, int threads) {
  const BondLoads env(loads);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  const pdem::Scene scene = notched_bar();
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.partial_volume = weighted;
  cfg.surface_correction = weighted;
  const pdem::Horizon hz(h, cfg.m_ratio, cfg.partial_volume);
  pdem::Solver<Law> s(scene, make_law<Law>(hz), cfg);
  const double v = 0.03, L = 16 * h;
  s.prescribe_velocity(s.select([](const Vec3d& X) { return X.x() < 2 * h; }), Vec3d(-v, 0, 0), pdem::dof_x);
  s.prescribe_velocity(s.select([&](const Vec3d& X) { return X.x() > L - 2 * h; }), Vec3d(v, 0, 0), pdem::dof_x);
  s.set_velocity([&](const Vec3d& X) { return Vec3d(v * (X.x() - 0.5 * L) / (0.5 * L), 0, 0); });
  s.run(100);
  Result<Law> r;
  r.ux = s.state().u.x;
  r.fx = s.state().f.x;
  r.fy = s.state().f.y;
  r.fz = s.state().f.z;
  r.hist = s.bond_history();
  r.loads = s.bond_loads();
  r.broken = s.diagnostics().broken_bonds;
  omp_set_num_threads(saved);
  return r;
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0;
}

template <class Law>
void check_same(const Result<Law>& a, const Result<Law>& b) {
  CHECK(same_bits(a.ux, b.ux));
  CHECK(same_bits(a.fx, b.fx));
  CHECK(same_bits(a.fy, b.fy));
  CHECK(same_bits(a.fz, b.fz));
  CHECK(same_bits(a.hist, b.hist));
  CHECK(a.broken == b.broken);
}

}  // namespace

TEST_CASE_TEMPLATE("bond loads: gather and scalar loads give bitwise the same states on a damaging bar (same "
                   "operations on the same lanes)",
                   Law, pdem::Pmb<float>, pdem::Pmb<double>, pdem::BilinearSoftening<float>,
                   pdem::BilinearSoftening<double>) {
  for (bool weighted : {false, true}) {
    CAPTURE(weighted);
    const auto g = run<Law>("gather", weighted, 1);
    const auto s = run<Law>("scalar", weighted, 1);
    const auto s2 = run<Law>("scalar", weighted, 2);
    CHECK(g.loads == "gather");
    CHECK(s.loads == "scalar");
    CHECK(g.broken > 0);  // the run does break bonds beyond the pre-crack's
    check_same(g, s);
    check_same(s, s2);
    const auto a = run<Law>("auto", weighted, 2);
    CHECK((a.loads == "gather" || a.loads == "scalar"));
    check_same(g, a);
  }
}

TEST_CASE("bond loads: an unknown PDEM_BOND_LOADS is refused, naming the variable") {
  const BondLoads env("fast");
  const pdem::Scene scene = notched_bar();
  const pdem::Horizon hz(h);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  CHECK_THROWS_WITH_AS((pdem::Solver<pdem::Pmb<double>>(scene, make_law<pdem::Pmb<double>>(hz), cfg)),
                       doctest::Contains("PDEM_BOND_LOADS = fast"), pdem::InvalidArgument);
}
