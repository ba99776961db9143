// The lattice bond loop walks bond runs (detail/bond_runs.hpp): one lattice
// offset from a range of consecutive nodes of a row to a range of
// consecutive neighbours, one node per vector lane, the history in slots
// laid out run by run and written back to the CSR history when it changes.
// Oracles: the run table is a permutation of the families whose size on a
// box follows from counting (each row meets each offset whose neighbour row
// exists in exactly one run); the forces, histories and intact counts are
// bitwise those of a plain sequential loop over each node's CSR row
// written here from the model's definitions (docs/model.md 2: xi = h n,
// 1/|xi| rounded once, d = xi + u_j - u_i, s = |d|/|xi| - 1), while bonds
// break and soften; with partial volumes and the surface correction they
// agree with the same loop using reference_bond_weight() in double.
// Compiled as the benchmarks are (-march=native under PDEM_NATIVE,
// -fno-math-errno), so that the vector loop is the one checked.
#include "../scoped_env.hpp"
#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace {

using pdem::Vec3d;
constexpr double E = 4.5e6, h = 1e-3;

using Env = pdem::test::ScopedEnv;

// A bar nx x 8 x 8 h (rows of nx nodes along x) cut half-way through from
// one side at x = 8 h.
pdem::Scene notched_bar(int nx = 16) {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d(nx * h, 8 * h, 8 * h)), pdem::Material{}, "bar");
  scene.add_precrack(pdem::Polygon::rectangle(Vec3d(8 * h, 4 * h, 0), Vec3d(0, 5 * h, 0), Vec3d(0, 0, 4 * h)));
  return scene;
}

template <class Law>
Law make_law(const pdem::Horizon& hz) {
  using T = typename Law::scalar_type;
  const double c = pdem::micromodulus(E, hz, pdem::Calibration::lattice);
  if constexpr (std::is_same_v<Law, pdem::Pmb<T>>) return Law(c, 0.01, hz.delta());
  else return Law(c, 0.004, 0.02, hz.delta());
}

template <class Law>
pdem::Solver<Law> pulled_bar(bool weighted, int steps, int nx = 16) {
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.partial_volume = weighted;
  cfg.surface_correction = weighted;
  const pdem::Horizon hz(h, cfg.m_ratio, cfg.partial_volume);
  pdem::Solver<Law> s(notched_bar(nx), make_law<Law>(hz), cfg);
  const double v = 0.03, L = nx * h;
  s.prescribe_velocity(s.select([](const Vec3d& X) { return X.x() < 2 * h; }), Vec3d(-v, 0, 0), pdem::dof_x);
  s.prescribe_velocity(s.select([&](const Vec3d& X) { return X.x() > L - 2 * h; }), Vec3d(v, 0, 0), pdem::dof_x);
  s.set_velocity([&](const Vec3d& X) { return Vec3d(v * (X.x() - 0.5 * L) / (0.5 * L), 0, 0); });
  s.run(steps);
  return s;
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0;
}

template <class Law>
struct Reference {
  using T = typename Law::scalar_type;
  std::vector<T> fx, fy, fz;
  std::vector<typename Law::history_type> hist;
  std::vector<pdem::index_t> intact;
  std::vector<double> scale;  // V_i sum_j |f_ij| per node: the size of the terms summed
};

// The plain loop: node by node, bond by bond in CSR order, in T. With
// `weighted`, in double with reference_bond_weight() (no bitwise claim).
template <class Law, class S>
Reference<Law> plain_loop(const S& s, bool weighted) {
  using T = typename Law::scalar_type;
  const auto& st = s.state();
  const auto& fam = s.families();
  Reference<Law> r;
  r.hist = s.bond_history();
  const std::size_t n = s.num_nodes();
  r.fx.assign(n, T(0));
  r.fy.assign(n, T(0));
  r.fz.assign(n, T(0));
  r.intact.assign(n, 0);
  r.scale.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Law& law = s.laws()[std::size_t(st.body[i])];
    T ax = T(0), ay = T(0), az = T(0);
    double bx = 0, by = 0, bz = 0, mag = 0;
    pdem::index_t ni = 0;
    for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k) {
      const std::size_t j = std::size_t(fam.neighbors[std::size_t(k)]);
      long m[3];
      for (int c = 0; c < 3; ++c) {
        const auto* X = c == 0 ? st.X.x.data() : c == 1 ? st.X.y.data() : st.X.z.data();
        m[c] = std::lround((double(X[j]) - double(X[i])) / h);
      }
      const long n2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
      const T il0 = T(1.0 / (h * std::sqrt(double(n2))));
      // xi = h n, each component rounded once to T (volatile: not fused
      // into the addition below).
      volatile T xi[3] = {T(m[0]) * T(h), T(m[1]) * T(h), T(m[2]) * T(h)};
      const T dx = xi[0] + (st.u.x[j] - st.u.x[i]);
      const T dy = xi[1] + (st.u.y[j] - st.u.y[i]);
      const T dz = xi[2] + (st.u.z[j] - st.u.z[i]);
      const T l = std::sqrt(dx * dx + dy * dy + dz * dz);
      const T fd = law.update(l * il0 - T(1), r.hist[std::size_t(k)]);
      if (weighted) {
        const double c = double(fd) * s.reference_bond_weight(i, std::size_t(k)) / double(l);
        bx += c * double(dx);
        by += c * double(dy);
        bz += c * double(dz);
        mag += std::abs(c) * double(l);
      } else {
        const T c = fd * st.volume[j] / l;
        ax += c * dx;
        ay += c * dy;
        az += c * dz;
        mag += std::abs(double(c)) * double(l);
      }
      ni += Law::is_broken(r.hist[std::size_t(k)]) ? 0 : 1;
    }
    if (weighted) {
      ax = T(bx);
      ay = T(by);
      az = T(bz);
    }
    r.fx[i] = ax * st.volume[i];
    r.fy[i] = ay * st.volume[i];
    r.fz[i] = az * st.volume[i];
    r.intact[i] = ni;
    r.scale[i] = mag * double(st.volume[i]);
  }
  return r;
}

// Largest |a_i - b_i| relative to the size of the terms of node i's sum.
template <class T>
double max_rel_diff(const std::vector<T>& a, const std::vector<T>& b, const std::vector<double>& scale) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (scale[i] > 0) d = std::max(d, std::abs(double(a[i]) - double(b[i])) / scale[i]);
  return d;
}

// Adds a uniform stretch `e` along x to the displacements: bonds along x
// reach s ~ e in the next evaluation.
template <class S>
void stretch_more(S& s, double e) {
  auto& st = s.state();
  for (std::size_t i = 0; i < s.num_nodes(); ++i) st.u.x[i] += decltype(st.u.x[i] + 0)(e * (double(st.X.x[i]) - 8 * h));
}

}  // namespace

TEST_CASE("bond runs: on a box the table holds every bond once, in runs as many as counting gives") {
  // 12 x 5 x 4 nodes, delta = 3 h: rows along x (the fill order), 20 rows.
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(Vec3d::Zero(), Vec3d(12 * h, 5 * h, 4 * h)), pdem::Material{}, "box");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Horizon hz(h);
  pdem::Solver<pdem::Pmb<double>> s(scene, make_law<pdem::Pmb<double>>(hz), cfg);
  CHECK(std::string(s.bond_loop()) == "runs");
  const auto& fam = s.families();
  // Every row (y, z) meets the offset (a, b, c), |n|^2 <= 9, in one run when
  // row (y + b, z + c) exists and 12 - |a| > 0.
  long expected = 0;
  for (int y = 0; y < 5; ++y)
    for (int z = 0; z < 4; ++z)
      for (int a = -3; a <= 3; ++a)
        for (int b = -3; b <= 3; ++b)
          for (int c = -3; c <= 3; ++c) {
            const int n2 = a * a + b * b + c * c;
            if (n2 == 0 || n2 > 9 || y + b < 0 || y + b >= 5 || z + c < 0 || z + c >= 4) continue;
            ++expected;
          }
  // Rebuild the table from the public families and offsets computed here.
  std::vector<std::uint16_t> code(fam.num_bonds());
  const auto& X = s.state().X;
  for (std::size_t i = 0; i < s.num_nodes(); ++i)
    for (auto k = fam.offsets[i]; k < fam.offsets[i + 1]; ++k) {
      const std::size_t j = std::size_t(fam.neighbors[std::size_t(k)]);
      unsigned cd = 0;
      for (int c = 0; c < 3; ++c) {
        const auto* x = c == 0 ? X.x.data() : c == 1 ? X.y.data() : X.z.data();
        cd |= unsigned(std::lround((double(x[j]) - double(x[i])) / h) + 15) << (5 * c);
      }
      code[std::size_t(k)] = std::uint16_t(cd);
    }
  const pdem::detail::BondRuns R = pdem::detail::build_bond_runs(fam, code.data());
  CHECK(R.num_rows() == 20);
  CHECK(long(R.num_runs()) == expected);
  std::set<long> seen;
  for (std::size_t r = 0; r < R.num_rows(); ++r) {
    const std::size_t i0 = std::size_t(R.row_begin[r]);
    CHECK(R.row_begin[r + 1] - R.row_begin[r] == 12);
    for (auto q = R.row_run[r]; q < R.row_run[r + 1]; ++q) {
      const auto u = R.runs[q];
      CHECK(R.run_slot[q + 1] - R.run_slot[q] == u.len);
      for (int t = 0; t < u.len; ++t) {
        const std::size_t i = i0 + std::size_t(u.t0 + t);
        const auto p = std::size_t(R.run_slot[q] + t);
        const long k = long(fam.offsets[i] + R.slot_pos[p]);
        CHECK(fam.neighbors[std::size_t(k)] == pdem::index_t(i) + u.D);  // the slot is the run's bond
        CHECK(code[std::size_t(k)] == u.code);
        seen.insert(k);
      }
    }
  }
  CHECK(seen.size() == fam.num_bonds());  // each bond once (slots == bonds)
  CHECK(R.slot_pos.size() == fam.num_bonds());
}

TEST_CASE_TEMPLATE("bond runs: forces, histories and intact counts are bitwise a plain loop over the CSR rows while "
                   "bonds break and soften",
                   Law, pdem::Pmb<float>, pdem::Pmb<double>, pdem::BilinearSoftening<float>,
                   pdem::BilinearSoftening<double>) {
  const pdem::test::ThreadCount tc(2);
  // Both ways through a run (Solver::bond_blocks): in whole blocks of 16
  // lanes and exactly (PMB: exactly both times). Rows of 16 nodes (runs
  // of 13-16 bonds, one block each) and of 37 (runs of 34-37: two whole
  // blocks and a part).
  const char* loop = "exact";
  int nx = 16;
  SUBCASE("exactly, rows of 16") {}
  SUBCASE("exactly, rows of 37") { nx = 37; }
  SUBCASE("in blocks, rows of 16") { loop = "blocks"; }
  SUBCASE("in blocks, rows of 37") {
    loop = "blocks";
    nx = 37;
  }
  const Env env("PDEM_BOND_LOOP", loop);
  auto s = pulled_bar<Law>(false, 60, nx);
  REQUIRE(std::string(s.bond_loop()) == "runs");
  REQUIRE(s.bond_blocks() == (std::string(loop) == "blocks" && pdem::BondLawWithTrial<Law>));
  // 1.2 % more stretch: this evaluation breaks (PMB, s0 = 1 %) and softens
  // (bilinear, s1 = 0.4 %) bonds.
  stretch_more(s, 0.012);
  const auto ref = plain_loop<Law>(s, false);
  const auto before = s.bond_history();
  s.compute_forces();
  long changed = 0;
  for (std::size_t k = 0; k < before.size(); ++k) changed += std::memcmp(&before[k], &ref.hist[k], sizeof(before[k])) != 0;
  MESSAGE(changed << " bond histories change in the checked evaluation");
  CHECK(changed > 0);
  CHECK(same_bits(s.bond_history(), ref.hist));
  CHECK(same_bits(s.state().f.x, ref.fx));
  CHECK(same_bits(s.state().f.y, ref.fy));
  CHECK(same_bits(s.state().f.z, ref.fz));
  CHECK(same_bits(s.intact_bonds(), ref.intact));

  // An evaluation reads the histories the one before it changed: the loop
  // keeps its own copy in slot order, written back run by run. Between the
  // two, nothing touches the histories from outside (the mutable
  // bond_history() would make the loop gather its copy afresh). Loading
  // then unloading: a softened bond whose new damage was lost would take
  // the wrong secant on the way back (on the way out the envelope's force
  // does not depend on d). A run's bonds share one lattice offset m, and a
  // stretch e along x gives them about e m_x^2 / |m|^2: each step out
  // carries another offset past s1.
  for (int k = 0; k < 6; ++k) {
    stretch_more(s, k % 2 == 0 ? 0.004 : -0.003);
    const auto refk = plain_loop<Law>(s, false);
    s.compute_forces();
    const auto& cs = std::as_const(s);
    CHECK(same_bits(cs.bond_history(), refk.hist));
    CHECK(same_bits(cs.state().f.x, refk.fx));
    CHECK(same_bits(cs.state().f.y, refk.fy));
    CHECK(same_bits(cs.state().f.z, refk.fz));
    CHECK(same_bits(cs.intact_bonds(), refk.intact));
  }

  // History set from outside (bond_history()): every third bond broken.
  auto& hist = s.bond_history();
  for (std::size_t k = 0; k < hist.size(); k += 3) hist[k] = Law::broken_history();
  const auto ref2 = plain_loop<Law>(s, false);
  s.compute_forces();
  CHECK(same_bits(s.bond_history(), ref2.hist));
  CHECK(same_bits(s.state().f.x, ref2.fx));
  CHECK(same_bits(s.intact_bonds(), ref2.intact));
}

TEST_CASE_TEMPLATE("bond runs: with partial volumes and the surface correction the forces are the plain loop's with "
                   "reference_bond_weight()",
                   Law, pdem::Pmb<float>, pdem::Pmb<double>, pdem::BilinearSoftening<float>,
                   pdem::BilinearSoftening<double>) {
  using T = typename Law::scalar_type;
  auto s = pulled_bar<Law>(true, 60);
  stretch_more(s, 0.012);
  const auto ref = plain_loop<Law>(s, true);
  s.compute_forces();
  CHECK(same_bits(s.bond_history(), ref.hist));
  CHECK(same_bits(s.intact_bonds(), ref.intact));
  // About 120 terms, each within a few ulp of T.
  const double tol = std::is_same_v<T, float> ? 1e-5 : 1e-13;
  CHECK(max_rel_diff(s.state().f.x, ref.fx, ref.scale) < tol);
  CHECK(max_rel_diff(s.state().f.y, ref.fy, ref.scale) < tol);
  CHECK(max_rel_diff(s.state().f.z, ref.fz, ref.scale) < tol);
}

TEST_CASE_TEMPLATE("bond runs: a damaging run is bitwise the same on 1 and 2 threads, in blocks and exactly", Law,
                   pdem::Pmb<double>, pdem::BilinearSoftening<float>) {
  auto run = [](int threads, const char* loop) {
    const pdem::test::ThreadCount tc(threads);
    const Env env("PDEM_BOND_LOOP", loop);
    return pulled_bar<Law>(true, 150);
  };
  const auto a = run(1, "exact");
  for (const auto& tl : {std::pair{2, "exact"}, {1, "blocks"}, {2, "blocks"}}) {
    const int threads = tl.first;  // not a structured binding: Clang 14 refuses those in CAPTURE
    const char* loop = tl.second;
    CAPTURE(threads);
    CAPTURE(loop);
    const auto b = run(threads, loop);
    CHECK(a.diagnostics().broken_bonds > 0);
    CHECK(same_bits(a.state().u.x, b.state().u.x));
    CHECK(same_bits(a.state().u.y, b.state().u.y));
    CHECK(same_bits(a.state().f.z, b.state().f.z));
    CHECK(same_bits(a.bond_history(), b.bond_history()));
  }
}

TEST_CASE("bond runs: PDEM_BOND_LOOP names itself when its value is not one it knows") {
  const Env env("PDEM_BOND_LOOP", "fast");
  CHECK_THROWS_WITH_AS(pulled_bar<pdem::Pmb<double>>(false, 0), doctest::Contains("PDEM_BOND_LOOP"),
                       pdem::InvalidArgument);
}

// parallel::rcb_across_rows, the bisection of a distributed run
// (docs/scaling.md), cuts across these rows only: a row is the nodes one step
// apart along x with the same y and z (the fill order), so no row has two
// owners, and the parts' weights are their nodes' bond counts.
TEST_CASE("rcb across rows: no lattice row is split, and the parts weigh their bond counts") {
  pdem::Scene scene(h);
  scene.add_body(pdem::Box(pdem::Vec3d::Zero(), pdem::Vec3d(20 * h, 7 * h, 5 * h)), pdem::Material{}, "box");
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Horizon hz(h);
  pdem::Solver<pdem::Pmb<double>> s(scene, pdem::Pmb<double>(1e18, 0.01, hz.delta()), cfg);
  const auto& X = s.state().X;
  const auto& fam = s.families();
  for (int parts : {2, 3, 4, 7}) {
    CAPTURE(parts);
    const auto p = pdem::parallel::rcb_across_rows(s, parts);
    REQUIRE(p.parts() == parts);
    std::vector<double> weight(std::size_t(parts), 0.0);
    long split = 0;
    for (std::size_t i = 0; i < s.num_nodes(); ++i) {
      weight[std::size_t(p.owner[i])] += double(fam.offsets[i + 1] - fam.offsets[i]);
      const bool same_row = i > 0 && std::abs(X.x[i] - X.x[i - 1] - h) < 1e-9 && X.y[i] == X.y[i - 1] &&
                            X.z[i] == X.z[i - 1];
      if (same_row && p.owner[i] != p.owner[i - 1]) ++split;
    }
    CHECK(split == 0);
    for (int q = 0; q < parts; ++q) CHECK(weight[std::size_t(q)] == doctest::Approx(p.weight[std::size_t(q)]));
    if (parts == 2) {
      // Whole rows move between the parts, so two parts differ by at most
      // the heaviest plane of rows across the cut (here y, the longer side).
      std::vector<double> plane(7, 0.0);
      for (std::size_t i = 0; i < s.num_nodes(); ++i)
        plane[std::size_t(std::lround(X.y[i] / h - 0.5))] += double(fam.offsets[i + 1] - fam.offsets[i]);
      const double heaviest = *std::max_element(plane.begin(), plane.end());
      CHECK(std::abs(weight[0] - weight[1]) <= heaviest);
    }
  }
}

// parallel::detail::live_work, the balancer's measure of a node's work
// (docs/scaling.md, "Migration and rebalancing"): the lattice loop
// evaluates a row's broken bonds as it does its intact ones (their force
// is 0, their cost is not), so they count. Counting the intact bonds alone
// (before session 22) made a cracked rank look lighter than it ran.
TEST_CASE("live work: on the lattice a node's broken bonds are work as its intact ones are") {
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  const pdem::Horizon hz(h, cfg.m_ratio, cfg.partial_volume);
  using Law = pdem::BilinearSoftening<double>;
  pdem::Solver<Law> s(notched_bar(), make_law<Law>(hz), cfg);  // the pre-crack breaks bonds
  REQUIRE_FALSE(s.node_rows().empty());                       // the lattice loop
  s.step();
  const auto& fam = s.families();
  const std::vector<double> w = pdem::parallel::detail::live_work(s, 0.0);
  long cracked = 0, wrong = 0;
  for (std::size_t i = 0; i < s.num_nodes(); ++i) {
    const auto bonds = fam.offsets[i + 1] - fam.offsets[i];
    cracked += s.intact_bonds()[i] < bonds ? 1 : 0;
    wrong += w[i] == 1.0 + double(bonds) ? 0 : 1;
  }
  CHECK(cracked > 0);
  CHECK(wrong == 0);
}
