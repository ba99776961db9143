// The contact pair kernel has two variants that differ only in how they
// load their inputs (Solver::contact_loads(): the vector loop's gathers, or
// scalar loads into lane buffers); each solver times both and keeps the
// faster, PDEM_CONTACT_LOADS forces one. The pair list is walked by rows
// (touching pairs queued for the lanes) or in whole blocks of consecutive
// pairs, touching or not (Solver::contact_pair_walk(), forced by
// PDEM_CONTACT_PAIRS). The oracle: the same operations on the same pairs,
// so every variant must give bitwise the same states, for both scalar
// types and thread counts. Built with -fno-math-errno (and
// -march=native under PDEM_NATIVE), as the benchmarks are, so that the
// vector loops are the ones compared. (The bond loop has one variant, with
// no indexed loads: tests/solver/bond_runs_test.cpp.)
#include "../scoped_env.hpp"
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
constexpr double h = 1e-3;

using Env = pdem::test::ScopedEnv;

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0;
}

// A cube of 12^3 free spheres (every bond broken) with random velocities on
// a frictional floor, under gravity: about 2800 contacts, sliding and
// rolling, for 80 steps (enough batches for the timed choice).
template <class T>
struct Packing {
  std::vector<T> ux, vx, fx, fy, fz, wz;
  std::string loads, walk;
  std::size_t contacts = 0;
};

// `bonded_half`: the bonds of the lower half stay intact (its listed pairs
// never touch), so that blocks of pairs mix bonded and free ones. `floor`:
// the packing rests on a wall (without one the node forces are summed
// differently: ContactEngine::gather).
template <class T>
Packing<T> run_packing(const char* loads, int threads, const char* pairs = nullptr, bool bonded_half = false,
                       bool floor = true) {
  const Env env("PDEM_CONTACT_LOADS", loads);
  const Env walk("PDEM_CONTACT_PAIRS", pairs);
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
  const auto& fam = s.families();
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    if (!bonded_half || s.state().X.z[i] > T(n / 2 * h))
      for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k) s.bond_history()[std::size_t(k)] = Law::broken_history();
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (std::size_t i = 0; i < s.num_nodes(); ++i) s.state().v.set(i, Vec3d(u(rng), u(rng), u(rng)));
  if (floor) s.add_wall({.point = {0, 0, 0}, .normal = {0, 0, 1}, .friction = 0.3, .name = "floor"});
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
  r.walk = s.contact_pair_walk();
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

TEST_CASE_TEMPLATE("contact pairs: whole blocks of pairs and the rows give bitwise the same DEM packing, bonded or "
                   "free" * doctest::test_suite("long"),
                   T, float, double) {
  // On one thread the blocks sum each node's pairs as they go, on two
  // threads gather() sums them afterwards, and the rows always do the
  // latter: the three must agree to the bit, with a floor or without.
  for (const auto& c : {std::pair{false, true}, std::pair{true, true}, std::pair{false, false}}) {
    const bool bonded_half = c.first, floor = c.second;
    CAPTURE(bonded_half);
    CAPTURE(floor);
    const auto r = run_packing<T>("gather", 1, "rows", bonded_half, floor);
    const auto b = run_packing<T>("gather", 1, "blocks", bonded_half, floor);
    const auto b2 = run_packing<T>("scalar", 2, "blocks", bonded_half, floor);
    MESSAGE(r.contacts << " contacts");
    CHECK(r.contacts > (bonded_half ? 1000u : 2000u));
    CHECK(r.walk == "rows");
    CHECK(b.walk == "blocks");
    CHECK(b.contacts == r.contacts);
    check_same(r, b);
    check_same(b, b2);
  }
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
  const Env loads("PDEM_CONTACT_LOADS", nullptr);
  const Env walk("PDEM_CONTACT_PAIRS", "columns");
  CHECK_THROWS_WITH_AS(S(scene, pdem::Pmb<double>::from_material(1e7, 1e9, pdem::Horizon(h)), cfg),
                       doctest::Contains("PDEM_CONTACT_PAIRS = columns"), pdem::InvalidArgument);
}
