// The lattice bond loop and the contact pair kernel each have two variants
// that differ only in how they load their inputs (Solver::bond_loads(),
// Solver::contact_loads(): the vector loop's gathers, or scalar loads into
// lane buffers); each solver times both and keeps the faster,
// PDEM_BOND_LOADS and PDEM_CONTACT_LOADS force one. The oracle: the same
// operations on the same lanes, so both variants must give bitwise the same
// states, for every law, scalar type, bond weighting and thread count.
// Built with -fno-math-errno (and -march=native under PDEM_NATIVE), as the
// benchmarks are, so that the vector loops are the ones compared.
#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

using pdem::Vec3d;
constexpr double E = 4.5e6, h = 1e-3;

// Sets an environment variable for one scope.
struct Env {
  Env(const char* name, const char* v) : m_name(name) { set(v); }
  ~Env() { set(nullptr); }
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;
  void set(const char* v) const {
#if defined(_WIN32)
    _putenv_s(m_name, v ? v : "");
#else
    if (v) setenv(m_name, v, 1);
    else unsetenv(m_name);
#endif
  }
  const char* m_name;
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
  const Env env("PDEM_BOND_LOADS", loads);
  const pdem::test::ThreadCount tc(threads);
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

// 7 s and 5.5 s per type on the loaded 2-core machine: "long", out of the
// sanitizer run (tests/CMakeLists.txt).
TEST_CASE_TEMPLATE("bond loads: gather and scalar loads give bitwise the same states on a damaging bar (same "
                   "operations on the same lanes)" * doctest::test_suite("long"),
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
  const Env env("PDEM_BOND_LOADS", "fast");
  const pdem::Scene scene = notched_bar();
  const pdem::Horizon hz(h);
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  CHECK_THROWS_WITH_AS((pdem::Solver<pdem::Pmb<double>>(scene, make_law<pdem::Pmb<double>>(hz), cfg)),
                       doctest::Contains("PDEM_BOND_LOADS = fast"), pdem::InvalidArgument);
}

namespace {

// A cube of 12^3 free spheres (every bond broken) with random velocities on
// a frictional floor, under gravity: about 2800 contacts, sliding and
// rolling, for 80 steps (enough batches for the timed choice).
template <class T>
struct Packing {
  std::vector<T> ux, vx, fx, fy, fz, wz;
  std::string loads;
  std::size_t contacts = 0;
};

template <class T>
Packing<T> run_packing(const char* loads, int threads) {
  const Env env("PDEM_CONTACT_LOADS", loads);
  const pdem::test::ThreadCount tc(threads);
  const int n = 12;
  pdem::Scene scene(h);
  pdem::Material m;
  m.E = 1e7;
  m.rho = 2000.0;
  m.restitution = 0.5;
  m.friction = 0.4;
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d::Constant(n * h)), m, "packing");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = {0, 0, -9.81};
  using Law = pdem::Pmb<T>;
  pdem::Solver<Law, pdem::HertzMindlin<T>> s(scene, Law::from_material(1e7, 1e9, pdem::Horizon(h)), cfg);
  for (auto& d : s.bond_history()) d = Law::broken_history();
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (std::size_t i = 0; i < s.num_nodes(); ++i) s.state().v.set(i, Vec3d(u(rng), u(rng), u(rng)));
  s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = 0.3, .name = "floor"});
  s.set_time_step(0.5 * s.stable_dt());
  s.run(80);
  Packing<T> r;
  r.ux = s.state().u.x;
  r.vx = s.state().v.x;
  r.fx = s.state().f.x;
  r.fy = s.state().f.y;
  r.fz = s.state().f.z;
  r.wz = s.angular_velocity().z;
  r.loads = s.contact_loads();
  r.contacts = s.num_contacts();
  return r;
}

template <class T>
void check_same(const Packing<T>& a, const Packing<T>& b) {
  CHECK(same_bits(a.ux, b.ux));
  CHECK(same_bits(a.vx, b.vx));
  CHECK(same_bits(a.fx, b.fx));
  CHECK(same_bits(a.fy, b.fy));
  CHECK(same_bits(a.fz, b.fz));
  CHECK(same_bits(a.wz, b.wz));
}

}  // namespace

TEST_CASE_TEMPLATE("contact loads: gather and scalar loads give bitwise the same DEM packing (same operations on the "
                   "same lanes)" * doctest::test_suite("long"),
                   T, float, double) {
  const auto g = run_packing<T>("gather", 1);
  const auto s = run_packing<T>("scalar", 1);
  const auto s2 = run_packing<T>("scalar", 2);
  const auto a = run_packing<T>(nullptr, 2);
  MESSAGE(g.contacts << " contacts; auto chose " << a.loads);
  CHECK(g.contacts > 2000);
  CHECK(g.loads == "gather");
  CHECK(s.loads == "scalar");
  CHECK((a.loads == "gather" || a.loads == "scalar"));
  check_same(g, s);
  check_same(s, s2);
  check_same(g, a);
}

TEST_CASE("contact loads: an unknown PDEM_CONTACT_LOADS is refused, naming the variable") {
  const Env env("PDEM_CONTACT_LOADS", "fast");
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d::Constant(4 * h)), pdem::Material{}, "block");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  using S = pdem::Solver<pdem::Pmb<double>, pdem::HertzMindlin<double>>;
  CHECK_THROWS_WITH_AS(S(scene, pdem::Pmb<double>::from_material(1e7, 1e9, pdem::Horizon(h)), cfg),
                       doctest::Contains("PDEM_CONTACT_LOADS = fast"), pdem::InvalidArgument);
}

// detail::transpose_records, the scalar-load bond variant's loads: four
// records at a time by vector loads and a transpose in registers (AVX in
// double, SSE in float), the rest one value at a time. Oracle: the
// definition, col[c][q] = rec[idx[q]].v[c], for every chunk length 0-13
// (each remainder of 4) and scattered, repeated indices.
TEST_CASE_TEMPLATE("transpose_records gives each record's fields in columns", T, float, double) {
  std::mt19937 rng(7);
  std::vector<pdem::detail::Record4<T>> rec(97);
  for (std::size_t r = 0; r < rec.size(); ++r)
    for (int c = 0; c < 4; ++c) rec[r].v[c] = T(1000 * r + c) + T(0.25);
  std::uniform_int_distribution<int> pick(0, int(rec.size()) - 1);
  for (int m = 0; m <= 13; ++m) {
    std::vector<int> idx(std::size_t(m) + 1);
    for (int& i : idx) i = pick(rng);
    if (m > 2) idx[2] = idx[0];  // a neighbour twice in one chunk
    std::vector<T> col[4];
    for (auto& c : col) c.assign(std::size_t(m) + 1, T(-1));
    pdem::detail::transpose_records(rec.data(), idx.data(), m, col[0].data(), col[1].data(), col[2].data(),
                                    col[3].data());
    for (int q = 0; q < m; ++q)
      for (int c = 0; c < 4; ++c) CHECK(col[c][std::size_t(q)] == rec[std::size_t(idx[std::size_t(q)])].v[c]);
    for (auto& c : col) CHECK(c[std::size_t(m)] == T(-1));  // nothing written past m
  }
}
