// Reproducibility (issue 2, docs/model.md 4): results are bitwise identical for 1,
// 2 and 3 OpenMP threads on a loaded, damaging body (every node loop writes
// only its own node, every reduction is serial), and float stays within a
// stated bound of double.
#include "../thread_count.hpp"

#include <pdem/pdem.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace {

using pdem::Vec3d;
constexpr double E = 4.5e6, h = 1e-3;
// 0.03 m/s per end for 200 steps (2.9 ms): mean strain ~1e-2, beyond s1 =
// 0.004 everywhere and beyond sc = 0.02 at the notch tip.
constexpr double v_damage = 0.03;

// A notched bar 20 x 10 x 10 h, bilinear softening, pulled apart at its
// ends (prescribed velocity on two layers, linear initial velocity field).
pdem::Scene notched_bar() {
  pdem::Scene s(h);
  s.add_body(pdem::Box(Vec3d::Zero(), Vec3d(20 * h, 10 * h, 10 * h)), pdem::Material{}, "bar");
  s.add_precrack(pdem::Polygon::rectangle(Vec3d(10 * h, 5 * h, 2 * h), Vec3d(0, 6 * h, 0), Vec3d(0, 0, 2.5 * h)));
  return s;
}

template <class T>
struct Result {
  std::vector<T> ux, uy, uz, vx, vy, vz;
  std::vector<float> hist;
  pdem::Families fam;
  double kinetic = 0, elastic = 0;
  long long broken = 0;  // broken directed bonds at the end
  long long precut = 0;  // of which cut by the pre-crack
};

template <class T>
Result<T> run(const pdem::Scene& scene, double v_end, long long steps, double s1, double sc) {
  const pdem::Horizon hz(h);
  const pdem::BilinearSoftening<T> law(pdem::micromodulus(E, hz, pdem::Calibration::lattice), s1, sc, hz.delta());
  pdem::SolverConfig cfg;
  cfg.quiet = true;
  cfg.gravity = Vec3d(0, 0, -9.81);
  pdem::Solver<pdem::BilinearSoftening<T>> s(scene, law, cfg);
  // The same dt for both precisions (the estimate is computed in double from
  // the law's c, which float rounds): the double one.
  const pdem::BilinearSoftening<double> law_d(pdem::micromodulus(E, hz, pdem::Calibration::lattice), s1, sc,
                                              hz.delta());
  pdem::Solver<pdem::BilinearSoftening<double>> ref(scene, law_d, cfg);
  s.set_time_step(ref.dt());
  const double L = 20 * h;
  s.prescribe_velocity(s.select([](const Vec3d& X) { return X.x() < 2 * h; }), Vec3d(-v_end, 0, 0), pdem::dof_x);
  s.prescribe_velocity(s.select([&](const Vec3d& X) { return X.x() > L - 2 * h; }), Vec3d(v_end, 0, 0), pdem::dof_x);
  s.set_velocity([&](const Vec3d& X) { return Vec3d(v_end * (X.x() - 0.5 * L) / (0.5 * L), 0, 0); });
  Result<T> r;
  r.precut = s.diagnostics().broken_bonds;
  s.run(steps);
  const auto& st = s.state();
  r.ux = st.u.x, r.uy = st.u.y, r.uz = st.u.z, r.vx = st.v.x, r.vy = st.v.y, r.vz = st.v.z;
  r.hist = s.bond_history();
  r.fam = s.families();
  const auto d = s.diagnostics();
  r.kinetic = d.kinetic;
  r.elastic = d.elastic;
  r.broken = d.broken_bonds;
  return r;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST_CASE_TEMPLATE("threads: 1, 2 and 3 OpenMP threads give bitwise identical states on a loaded, damaging body", T,
                   float, double) {
  const pdem::Scene scene = notched_bar();
  Result<T> one, two, three;
  {
    const pdem::test::ThreadCount tc(1);
    one = run<T>(scene, v_damage, 200, 0.004, 0.02);
  }
  {
    const pdem::test::ThreadCount tc(2);
    two = run<T>(scene, v_damage, 200, 0.004, 0.02);
  }
  {
    const pdem::test::ThreadCount tc(3);
    three = run<T>(scene, v_damage, 200, 0.004, 0.02);
  }
  // Damage has happened: some bonds softened, some broke beyond the notch.
  long long damaged = 0;
  for (float d : one.hist) damaged += (d > 0.0f && d < 1.0f) ? 1 : 0;
  MESSAGE(scene.num_nodes() << " nodes; after 200 steps " << one.broken - one.precut
                            << " directed bonds broken by the loading (" << one.precut << " by the pre-crack), "
                            << damaged << " softening");
  CHECK(damaged > 0);
  CHECK(one.broken > one.precut);
  for (const Result<T>* r : {&two, &three}) {
    CHECK(r->fam == one.fam);
    CHECK(same_bits(r->ux, one.ux));
    CHECK(same_bits(r->uy, one.uy));
    CHECK(same_bits(r->uz, one.uz));
    CHECK(same_bits(r->vx, one.vx));
    CHECK(same_bits(r->vy, one.vy));
    CHECK(same_bits(r->vz, one.vz));
    CHECK(same_bits(r->hist, one.hist));
    CHECK(r->broken == one.broken);
    CHECK(std::memcmp(&r->kinetic, &one.kinetic, sizeof(double)) == 0);
    CHECK(std::memcmp(&r->elastic, &one.elastic, sizeof(double)) == 0);
  }
}

TEST_CASE("float vs double: displacement difference after 300 steps of a loaded elastic body is below 20 eps_f / "
          "strain of the displacement scale") {
  // A bar stretched at 0.02 m/s per end for 300 steps (mean strain ~1e-2, no
  // softening: s1 far away). Float's stretch s = (|xi + du| - |xi|) / |xi|
  // has an absolute resolution of about eps_f = 6e-8 (rounding of lengths of
  // order h; computing the deformed bond from displacements keeps it from
  // growing with |X|), so each force carries a relative error ~ eps_f / s and
  // the displacement of a stable elastic body the same relative error, up to
  // the accumulation over steps. The bound allows a factor 20 for that.
  const pdem::Scene scene = notched_bar();
  const long long steps = 300;
  const auto f = run<float>(scene, 0.02, steps, 0.5, 1.0);
  const auto d = run<double>(scene, 0.02, steps, 0.5, 1.0);
  REQUIRE(d.broken == f.broken);  // only the pre-cracked bonds
  double umax = 0, diff = 0, strain = 0;
  for (std::size_t i = 0; i < d.ux.size(); ++i) {
    const Vec3d ud(d.ux[i], d.uy[i], d.uz[i]), uf(f.ux[i], f.uy[i], f.uz[i]);
    umax = std::max(umax, ud.norm());
    diff = std::max(diff, (uf - ud).norm());
  }
  strain = umax / (10 * h);  // end displacement over half the length
  const double eps_f = std::numeric_limits<float>::epsilon() / 2;
  const double bound = 20 * eps_f / strain * umax;
  MESSAGE("max |u_double| = " << umax << " m (strain ~ " << strain << "), max |u_float - u_double| = " << diff
                              << " m = " << diff / umax << " of it; bound " << bound / umax << " (20 eps_f / strain); "
                              << "elastic energy float/double - 1 = " << f.elastic / d.elastic - 1);
  CHECK(diff < bound);
  CHECK(std::abs(f.elastic / d.elastic - 1) < 1e-3);
}

TEST_CASE("float vs double on the damaging bar: same damage pattern up to a few bonds near threshold (reported)") {
  // Breakage is a threshold: a bond within float's stretch resolution of sc
  // may break in one precision only, after which the two runs differ
  // locally. The bound: differing bonds are a small fraction of the broken
  // ones, and the mean damage difference is small.
  const pdem::Scene scene = notched_bar();
  const auto f = run<float>(scene, v_damage, 200, 0.004, 0.02);
  const auto d = run<double>(scene, v_damage, 200, 0.004, 0.02);
  long long differ = 0;
  double dmax = 0, dsum = 0;
  for (std::size_t k = 0; k < d.hist.size(); ++k) {
    differ += (pdem::BilinearSoftening<double>::is_broken(d.hist[k]) !=
               pdem::BilinearSoftening<float>::is_broken(f.hist[k]))
                  ? 1
                  : 0;
    dmax = std::max(dmax, double(std::abs(d.hist[k] - f.hist[k])));
    dsum += std::abs(d.hist[k] - f.hist[k]);
  }
  const double dmean = dsum / double(d.hist.size());
  MESSAGE("directed bonds broken by the loading: double " << d.broken - d.precut << ", float " << f.broken - f.precut
                                                     << "; bonds broken in one only: "
                                           << differ << "; damage difference max " << dmax << ", mean " << dmean);
  CHECK(d.broken > d.precut);
  CHECK(differ <= std::max(8LL, (d.broken - d.precut) / 50));
  CHECK(dmean < 1e-3);
}
